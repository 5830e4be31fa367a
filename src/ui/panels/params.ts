/** The "Parameters" and "Overlays" panels: the deformation's parameters and the view's settings. */
import type { Store } from '../store';
import { changeLevel } from '../loading';
import { levelSize } from '../../core/pyramid';
import { demExtentMetres } from '../interaction';
import { fmtVertices, describeFoldOver } from '../format';
import {
  MAX_ALPHA, MAX_EXPONENT, MAX_FOV, MAX_LENGTH, MAX_VIEW_EXAGGERATION, MIN_ALPHA, MIN_EXPONENT, MIN_FOV, MIN_LENGTH,
  MIN_VIEW_EXAGGERATION,
} from '../../core/project/bounds';
import { bindNumberField, checkField, field, h, judgeNumber, numberInput, syncValue, type NumberRange } from './fields';

export const HINTS = {
  method: 'How the terrain between the handles follows them. IDW (inverse distance weighting) blends the handles\' moves by distance; MLS (moving least squares) moves the land as rigidly as it can, so a rotated range keeps its shape.',
  exponent: 'How quickly a handle\'s pull fades with distance (IDW exponent). Higher values keep each change close to its handle; lower values spread it over the whole terrain. 2 is a good start.',
  alpha: 'For MLS: how strongly the nearest handles dominate the rigid motion of the land around them. Higher values make the change more local.',
  radius: 'Limit the reach of every handle to this distance, in metres. Terrain farther than this from all handles stays exactly in place. Off: every handle influences the whole terrain a little.',
  preventFolds: 'Compose the deformation from small steps, and untangle the few cells they still squeeze over, so the terrain does not fold (where two handles swap places some folds can remain); slower.',
  radiusValue: 'The reach of every handle in metres, when the influence radius is on.',
  exaggeration: 'Stretches the elevations in the view, as panorama painters do to give mountains presence. It changes only what you see, not the deformation.',
  level: 'Resolution of the interactive preview. Level 0 is the DEM at full resolution; each further level halves it. Coarser levels keep the view responsive on big DEMs; handles keep their places across levels.',
  fov: 'Opening angle of the perspective camera, in degrees. A narrow angle flattens the panorama like a telephoto lens; a wide one stretches the foreground.',
  vectors: 'Arrows showing where and how far each part of the terrain was moved by the handles.',
  foldOver: 'Marks where the deformation folds the terrain over itself; such places show as artefacts in a panorama and should be avoided. In map view the folded cells are drawn over the terrain that covers them.',
  originalContours: 'Map view: the contour lines of the terrain as it was, over the deformed terrain, to see how far each landform moved.',
};

export function buildParamsPanel(store: Store, root: HTMLElement, overlaysRoot: HTMLElement, foldedEl: HTMLElement): void {
  const s0 = store.getState();

  const method = h('select', { id: 'p-method' },
    h('option', { value: 'idw', text: 'IDW' }),
    h('option', { value: 'mls', text: 'MLS' }));
  method.value = s0.params.method;
  method.addEventListener('change', () => store.dispatch({ type: 'setParams', params: { method: method.value as 'idw' | 'mls' } }));

  // The project schema's ranges (core/project/bounds.ts), so the panel never makes a project the schema refuses.
  const EXPONENT: NumberRange = { min: MIN_EXPONENT, max: MAX_EXPONENT };
  const ALPHA: NumberRange = { min: MIN_ALPHA, max: MAX_ALPHA };
  const RADIUS: NumberRange = { min: MIN_LENGTH, max: MAX_LENGTH, minOpen: true, maxOpen: true, unit: ' m' };
  const EXAGGERATION: NumberRange = { min: MIN_VIEW_EXAGGERATION, max: MAX_VIEW_EXAGGERATION };
  const FOV: NumberRange = { min: MIN_FOV, max: MAX_FOV, unit: '°' };

  const exponent = numberInput({ ...EXPONENT, step: 0.1, value: s0.params.exponent });
  exponent.id = 'p-exponent';
  const exponentMsg = bindNumberField(exponent, {
    label: 'Exponent t', range: EXPONENT, applied: () => String(store.getState().params.exponent),
    apply: (v) => store.dispatch({ type: 'setParams', params: { exponent: v } }),
  });

  const alpha = numberInput({ ...ALPHA, step: 0.1, value: s0.params.alpha });
  alpha.id = 'p-alpha';
  const alphaMsg = bindNumberField(alpha, {
    label: 'Alpha α', range: ALPHA, applied: () => String(store.getState().params.alpha),
    apply: (v) => store.dispatch({ type: 'setParams', params: { alpha: v } }),
  });

  const radiusOn = h('input', { id: 'p-radius-on' });
  const radius = numberInput({ min: MIN_LENGTH, max: MAX_LENGTH, step: 'any', value: 5000 });
  radius.id = 'p-radius';
  radius.disabled = true;
  // While the radius is off the field keeps the reach it would switch on with: that text is the value in force.
  let radiusShown = radius.value;
  const radiusMsg = bindNumberField(radius, {
    label: 'Influence radius', range: RADIUS,
    applied: () => { const r = store.getState().params.influenceRadius; return r === null ? radiusShown : String(r); },
    apply: (v) => { radiusShown = String(v); if (radiusOn.checked) store.dispatch({ type: 'setParams', params: { influenceRadius: v } }); },
  });
  radiusOn.addEventListener('change', () => {
    const j = judgeNumber(radius.value, radius.validity.badInput, RADIUS, 'Influence radius');
    if (!radiusOn.checked) store.dispatch({ type: 'setParams', params: { influenceRadius: null } });
    else store.dispatch({ type: 'setParams', params: { influenceRadius: 'value' in j ? j.value : Number(radiusShown) } });
  });

  const preventFolds = h('input', { id: 'p-prevent-folds' });
  preventFolds.addEventListener('change', () => store.dispatch({ type: 'setParams', params: { preventFolds: preventFolds.checked } }));

  const exaggeration = numberInput({ ...EXAGGERATION, step: 0.1, value: s0.exaggeration });
  exaggeration.id = 'p-exaggeration';
  const exaggerationMsg = bindNumberField(exaggeration, {
    label: 'Vertical exaggeration', range: EXAGGERATION, applied: () => String(store.getState().exaggeration),
    apply: (v) => store.dispatch({ type: 'setExaggeration', value: v }),
  });

  const level = h('select', { id: 'p-level' });
  level.addEventListener('change', () => changeLevel(store, Number(level.value)));

  const fov = numberInput({ ...FOV, step: 1, value: s0.fov });
  fov.id = 'p-fov';
  const fovMsg = bindNumberField(fov, {
    label: 'Field of view', range: FOV, applied: () => String(store.getState().fov),
    apply: (v) => store.dispatch({ type: 'setFov', value: v }),
  });

  const radiusField = checkField('Influence radius', HINTS.radius, radiusOn);
  root.append(
    field('Method', HINTS.method, method),
    field('Exponent t', HINTS.exponent, exponent, exponentMsg),
    field('Alpha α', HINTS.alpha, alpha, alphaMsg),
    radiusField,
    field('Influence radius in metres', HINTS.radiusValue, radius, radiusMsg),
    checkField('Prevent folds', HINTS.preventFolds, preventFolds),
    field('Vertical exaggeration', HINTS.exaggeration, exaggeration, exaggerationMsg),
    field('Pyramid level', HINTS.level, level),
    field('Field of view', HINTS.fov, fov, fovMsg),
  );

  const vectors = h('input', { id: 'o-vectors' });
  vectors.addEventListener('change', () => store.dispatch({ type: 'setOverlays', overlays: { vectors: vectors.checked } }));
  const foldOver = h('input', { id: 'o-foldover' });
  foldOver.addEventListener('change', () => store.dispatch({ type: 'setOverlays', overlays: { foldOver: foldOver.checked } }));
  const contours = h('input', { id: 'o-contours' });
  contours.addEventListener('change', () => store.dispatch({ type: 'setOverlays', overlays: { originalContours: contours.checked } }));
  overlaysRoot.append(checkField('Displacement arrows', HINTS.vectors, vectors), checkField('Fold-over', HINTS.foldOver, foldOver),
    checkField('Original contours', HINTS.originalContours, contours));

  const render = () => {
    const s = store.getState();
    syncValue(method, s.params.method);
    syncValue(exponent, String(s.params.exponent));
    syncValue(alpha, String(s.params.alpha));
    alpha.disabled = s.params.method !== 'mls';
    radiusOn.checked = s.params.influenceRadius !== null;
    radius.disabled = s.params.influenceRadius === null;
    if (s.params.influenceRadius !== null) { radiusShown = String(s.params.influenceRadius); syncValue(radius, radiusShown); }
    preventFolds.checked = s.params.preventFolds === true;
    syncValue(exaggeration, String(s.exaggeration));
    syncValue(fov, String(s.fov));
    vectors.checked = s.overlays.vectors;
    foldOver.checked = s.overlays.foldOver;
    contours.checked = s.overlays.originalContours;
    const steps = s.params.preventFolds && s.foldOver?.steps
      ? ` · ${s.foldOver.steps} fold-free step${s.foldOver.steps === 1 ? '' : 's'}${s.foldOver.repaired ? ', slivers untangled' : ''}` : '';
    foldedEl.textContent = s.foldOver ? describeFoldOver(s.foldOver) + steps : '';
  };

  const rebuildLevels = () => {
    const s = store.getState();
    level.replaceChildren();
    const full = s.fullDem;
    if (!full) return;
    for (let l = 0; l < s.levelCount; l++) {
      const { width: w, height: hh } = levelSize(full, l);
      level.append(h('option', { value: String(l), text: `${l}: ${w} × ${hh} (${fmtVertices(w * hh)} vertices)` }));
    }
    level.value = String(s.level);
  };

  store.subscribe((s, prev) => {
    if (s.fullDem !== prev.fullDem) {
      rebuildLevels();
      // A sensible reach for the influence radius: a quarter of the terrain's extent.
      if (s.params.influenceRadius === null) radius.value = radiusShown = String(Math.round(demExtentMetres(store) / 4));
    }
    if (s.level !== prev.level) level.value = String(s.level);
    if (s.params !== prev.params || s.exaggeration !== prev.exaggeration || s.fov !== prev.fov || s.overlays !== prev.overlays || s.foldOver !== prev.foldOver) render();
  });
  render();
}
