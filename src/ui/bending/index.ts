/**
 * Progressive bending in the app: the "Bending" panel section (presets, exaggeration, horizon, axis, the curve
 * graph), the axis arrow over the map view, and the view kept bent as the state says. See docs/app-bending.md.
 */
import { DEFAULT_BENDING, isFlatBending, MAX_EXAGGERATION, MIN_EXAGGERATION, type Bending, type BendingPresetName } from '../../core/bending';
import type { BerannApi } from '../app';
import { MAX_LENGTH, MIN_LENGTH } from '../../core/project/bounds';
import { bindNumberField, field, h, numberInput, syncValue, type NumberRange } from '../panels/fields';
import type { AppState } from '../store';
import { createAxisArrow } from './axis-arrow';
import { createCurveEditor } from './curve-editor';
import {
  applyPreset, axisDirection, frameFor, roundDirection, withCurve, withDirection, withExaggeration, withHorizon,
} from './model';
import { downloadStrip } from './strip';
import './bending.css';

// The project schema's bounds (src/core/bending/schema.ts), so the panel cannot make a bending the schema refuses.
const EXAGGERATION: NumberRange = { min: MIN_EXAGGERATION, max: MAX_EXAGGERATION };
/** The horizon radius is typed in km; the schema's bounds are metres. */
const HORIZON_KM: NumberRange = { min: MIN_LENGTH / 1000, max: MAX_LENGTH / 1000, minOpen: true, maxOpen: true, unit: ' km' };
const AXIS: NumberRange = { min: 0, max: 360, maxOpen: true, unit: '°' };
const STRIP_FOV: NumberRange = { min: 10, max: 359, unit: '°' };

const PRESETS: Array<{ name: BendingPresetName; label: string; hint: string }> = [
  { name: 'flat', label: 'Flat', hint: 'No bending: the terrain as it is, seen in ordinary perspective.' },
  { name: 'berann', label: 'Berann', hint: 'Like Berann\'s panoramas: the foreground seen from above, the background tilted away so the far mountains form the horizon, with their heights a little exaggerated.' },
  { name: 'horizonless', label: 'Horizonless', hint: 'The background is tilted up toward you, so distant terrain faces the viewer and no sky or horizon shows.' },
];

export function startBending(api: BerannApi): void {
  const { store, view } = api;
  const viewportEl = document.getElementById('viewport') ?? document.body;
  const dispatch = (b: Bending) => store.dispatch({ type: 'setBending', bending: b });

  // --- the view follows the state ---
  const applyToView = (s: AppState) => {
    const b = s.bending;
    view.setBending(isFlatBending(b) ? null : b, isFlatBending(b) ? null : frameFor(s, b));
  };
  store.subscribe((s, prev) => {
    if (s.bending !== prev.bending || s.dem !== prev.dem || s.fullDem !== prev.fullDem) applyToView(s);
  });
  applyToView(store.getState());

  // --- the panel ---
  const presetRow = h('div', { class: 'bending-presets', role: 'group', 'aria-label': 'Bending presets' });
  for (const p of PRESETS) {
    const b = h('button', { type: 'button', text: p.label, title: p.hint, 'data-preset': p.name });
    b.addEventListener('click', () => {
      const s = store.getState();
      const next = applyPreset(s, s.bending, p.name, view.getCamera());
      if (next) dispatch(next);
    });
    presetRow.append(b);
  }
  const fg = numberInput({ ...EXAGGERATION, step: 0.1, value: 1 });
  const bg = numberInput({ ...EXAGGERATION, step: 0.1, value: 1 });
  const horizon = numberInput({ min: HORIZON_KM.min, step: 'any', value: 0 });
  horizon.value = '';
  horizon.placeholder = 'none';
  const axis = numberInput({ min: 0, max: 360, step: 1, value: 0 });
  const curve = createCurveEditor((c) => dispatch(withCurve(store.getState().bending, c)));

  // As in the Parameters panel: a refused value is marked and applies nothing; leaving the field shows the value
  // in force again (the strings are those render() shows).
  const horizonShown = () => { const r = store.getState().bending.horizon.radius; return r === null ? '' : String(Math.round(r) / 1000); };
  const fgMsg = bindNumberField(fg, {
    label: 'Foreground exaggeration', range: EXAGGERATION, applied: () => String(store.getState().bending.exaggeration.foreground),
    apply: (v) => dispatch(withExaggeration(store.getState().bending, 'foreground', v)),
  });
  const bgMsg = bindNumberField(bg, {
    label: 'Background exaggeration', range: EXAGGERATION, applied: () => String(store.getState().bending.exaggeration.background),
    apply: (v) => dispatch(withExaggeration(store.getState().bending, 'background', v)),
  });
  const horizonMsg = bindNumberField(horizon, {
    label: 'Horizon radius', range: HORIZON_KM, applied: horizonShown,
    apply: (km) => dispatch(withHorizon(store.getState().bending, km * 1000)),
    // Empty is "no horizon", not a missing value.
    empty: () => dispatch(withHorizon(store.getState().bending, null)),
  });
  const axisMsg = bindNumberField(axis, {
    label: 'Axis direction', range: AXIS, applied: () => String(axisDirection(store.getState().bending, view.getCamera())),
    apply: (v) => { const s = store.getState(); dispatch(withDirection(s, s.bending, v, view.getCamera())); },
  });

  const section = h('section', { class: 'bending', 'aria-labelledby': 'bending-heading' },
    h('h2', { id: 'bending-heading', text: 'Bending' }),
    presetRow,
    field('Foreground exaggeration', 'How much the heights are stretched at the near edge of the panorama (1 = true heights).', fg, fgMsg),
    field('Background exaggeration', 'How much the heights are stretched at the far edge; in between it changes evenly. Painters raise distant peaks so they still read at small scale.', bg, bgMsg),
    field('Horizon radius (km)', 'Lets the far corners fall away like the curve of the Earth, strongest in the background. Smaller is more curved; empty for none.', horizon, horizonMsg),
    field('Axis direction (°)', 'The direction you look across the panorama, from foreground to background, in degrees clockwise from north. Drag the arrow in the map view to turn it. Until you set it, it follows the camera.', axis, axisMsg),
    h('div', { class: 'bending-curve-field' }, h('div', { class: 'bending-curve-label', text: 'Bending curve', 'aria-hidden': 'true' }), curve.element),
  );
  const stripFov = numberInput({ ...STRIP_FOV, step: 5, value: 120 });
  // Not part of the project: the field's last accepted value is what the button uses.
  let stripFovValue = 120;
  const stripFovMsg = bindNumberField(stripFov, {
    label: 'Strip field of view', range: STRIP_FOV, applied: () => String(stripFovValue), apply: (v) => { stripFovValue = v; },
  });
  const stripButton = h('button', { type: 'button', text: 'Download strip panorama',
    title: 'Saves the perspective view as a wide strip PNG, as if the camera turned on the spot: each column is an equal step of the turn (a cylindrical panorama).' });
  stripButton.addEventListener('click', () => {
    try {
      const name = downloadStrip(view, viewportEl, stripFovValue, store.getState().fov);
      store.dispatch({ type: 'status', text: `Saved the strip panorama ${name}.` });
    } catch (e) {
      store.dispatch({ type: 'error', message: `The strip panorama could not be made: ${(e as Error).message}` });
    }
  });
  section.append(
    field('Strip field of view (°)', 'How far the strip panorama reaches to the left and right, in degrees of turn (120 is a wide panorama).', stripFov, stripFovMsg),
    stripButton,
  );
  const panel = document.querySelector('aside.panel');
  (panel ?? document.body).append(section);

  const render = (s: AppState) => {
    const b = s.bending;
    syncValue(fg, String(b.exaggeration.foreground));
    syncValue(bg, String(b.exaggeration.background));
    syncValue(horizon, b.horizon.radius === null ? '' : String(Math.round(b.horizon.radius) / 1000));
    syncValue(axis, String(axisDirection(b, view.getCamera())));
    const f = frameFor(s, { ...b, axis: { direction: axisDirection(b, view.getCamera()) } });
    curve.render(b.curve, f ? f.length : 1);
    for (const btn of presetRow.querySelectorAll('button')) btn.disabled = !s.dem;
  };
  store.subscribe((s, prev) => { if (s.bending !== prev.bending || s.dem !== prev.dem) render(s); });
  render(store.getState());

  // --- the axis arrow over the map view ---
  const arrow = createAxisArrow(view, viewportEl, (d, final) => {
    const s = store.getState();
    dispatch(withDirection(s, s.bending, roundDirection(d), view.getCamera()));
    if (final) syncValue(axis, String(store.getState().bending.axis.direction));
  });
  // Redrawn when something it depends on changes, not every frame: the camera (the view's camerachange), the
  // state (view mode, terrain, bending) and the viewport's size. Coalesced to one redraw per frame, which also lets
  // the view take a new view mode before the arrow is projected.
  const redraw = () => {
    const s = store.getState();
    if (s.viewMode === 'perspective' || !s.dem) {
      arrow.update(false, 0, [0, 0, 0], 0);
      if (s.dem && s.bending === DEFAULT_BENDING) syncValue(axis, String(axisDirection(s.bending, view.getCamera())));
      return;
    }
    const f = frameFor(s, { ...s.bending, axis: { direction: axisDirection(s.bending, view.getCamera()) } });
    if (f) {
      const cs = (f.sMin + f.sMax) / 2, ct = (f.tMin + f.tMax) / 2;
      const c: [number, number, number] = [f.axis[0] * cs + f.across[0] * ct, f.axis[1] * cs + f.across[1] * ct, f.base];
      arrow.update(true, f.direction, c, f.length * 0.35);
      // While it follows the camera, the axis field shows the camera's direction as it turns.
      if (s.bending === DEFAULT_BENDING) syncValue(axis, String(f.direction));
    } else arrow.update(false, 0, [0, 0, 0], 0);
  };
  let redrawRequest = 0;
  const scheduleRedraw = () => {
    if (redrawRequest) return;
    redrawRequest = requestAnimationFrame(() => { redrawRequest = 0; redraw(); });
  };
  view.on('camerachange', scheduleRedraw);
  store.subscribe((s, prev) => {
    if (s.viewMode !== prev.viewMode || s.secondPane !== prev.secondPane || s.dem !== prev.dem || s.fullDem !== prev.fullDem
      || s.bending !== prev.bending) scheduleRedraw();
  });
  // The arrow is drawn in page coordinates: a viewport that changes size (or a window that does) moves it.
  new ResizeObserver(scheduleRedraw).observe(viewportEl);
  window.addEventListener('resize', scheduleRedraw);
  scheduleRedraw();
}
