/** The "Parameters" and "Overlays" panels: the deformation's parameters and the view's settings. */
import type { Store } from '../store';
import { changeLevel } from '../loading';
import { levelSize } from '../../core/pyramid';
import { demExtentMetres } from '../interaction';
import { fmtVertices, describeFoldOver } from '../format';
import { checkField, field, h, numberInput, readNumber, syncValue } from './fields';

export const HINTS = {
  method: 'How the terrain between the handles follows them. IDW (inverse distance weighting) blends the handles\' moves by distance; MLS (moving least squares) moves the land as rigidly as it can, so a rotated range keeps its shape.',
  exponent: 'How quickly a handle\'s pull fades with distance (IDW exponent). Higher values keep each change close to its handle; lower values spread it over the whole terrain. 2 is a good start.',
  alpha: 'For MLS: how strongly the nearest handles dominate the rigid motion of the land around them. Higher values make the change more local.',
  radius: 'Limit the reach of every handle to this distance, in metres. Terrain farther than this from all handles stays exactly in place. Off: every handle influences the whole terrain a little.',
  preventFolds: 'Compose the deformation from small steps so the terrain folds far less (a few squeezed cells can still fold, and a handle whose path meets another\'s can miss its target); slower.',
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

  const exponent = numberInput({ min: 1, max: 10, step: 0.1, value: s0.params.exponent });
  exponent.id = 'p-exponent';
  exponent.addEventListener('input', () => { const v = readNumber(exponent); if (v !== null) store.dispatch({ type: 'setParams', params: { exponent: v } }); });

  const alpha = numberInput({ min: 0.1, max: 10, step: 0.1, value: s0.params.alpha });
  alpha.id = 'p-alpha';
  alpha.addEventListener('input', () => { const v = readNumber(alpha); if (v !== null) store.dispatch({ type: 'setParams', params: { alpha: v } }); });

  const radiusOn = h('input', { id: 'p-radius-on' });
  const radius = numberInput({ min: 1, step: 'any', value: 5000 });
  radius.id = 'p-radius';
  radius.disabled = true;
  const applyRadius = () => {
    const v = readNumber(radius);
    if (!radiusOn.checked) store.dispatch({ type: 'setParams', params: { influenceRadius: null } });
    else if (v !== null) store.dispatch({ type: 'setParams', params: { influenceRadius: v } });
  };
  radiusOn.addEventListener('change', applyRadius);
  radius.addEventListener('input', applyRadius);

  const preventFolds = h('input', { id: 'p-prevent-folds' });
  preventFolds.addEventListener('change', () => store.dispatch({ type: 'setParams', params: { preventFolds: preventFolds.checked } }));

  const exaggeration = numberInput({ min: 0.1, max: 20, step: 0.1, value: s0.exaggeration });
  exaggeration.id = 'p-exaggeration';
  exaggeration.addEventListener('input', () => { const v = readNumber(exaggeration); if (v !== null) store.dispatch({ type: 'setExaggeration', value: v }); });

  const level = h('select', { id: 'p-level' });
  level.addEventListener('change', () => changeLevel(store, Number(level.value)));

  const fov = numberInput({ min: 5, max: 120, step: 1, value: s0.fov });
  fov.id = 'p-fov';
  fov.addEventListener('input', () => { const v = readNumber(fov); if (v !== null) store.dispatch({ type: 'setFov', value: v }); });

  const radiusField = checkField('Influence radius', HINTS.radius, radiusOn);
  root.append(
    field('Method', HINTS.method, method),
    field('Exponent t', HINTS.exponent, exponent),
    field('Alpha α', HINTS.alpha, alpha),
    radiusField,
    field('Influence radius in metres', HINTS.radiusValue, radius),
    checkField('Prevent folds', HINTS.preventFolds, preventFolds),
    field('Vertical exaggeration', HINTS.exaggeration, exaggeration),
    field('Pyramid level', HINTS.level, level),
    field('Field of view', HINTS.fov, fov),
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
    if (s.params.influenceRadius !== null) syncValue(radius, String(s.params.influenceRadius));
    preventFolds.checked = s.params.preventFolds === true;
    syncValue(exaggeration, String(s.exaggeration));
    syncValue(fov, String(s.fov));
    vectors.checked = s.overlays.vectors;
    foldOver.checked = s.overlays.foldOver;
    contours.checked = s.overlays.originalContours;
    const steps = s.params.preventFolds && s.foldOver?.steps ? ` · ${s.foldOver.steps} fold-free step${s.foldOver.steps === 1 ? '' : 's'}` : '';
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
      if (s.params.influenceRadius === null) radius.value = String(Math.round(demExtentMetres(store) / 4));
    }
    if (s.level !== prev.level) level.value = String(s.level);
    if (s.params !== prev.params || s.exaggeration !== prev.exaggeration || s.fov !== prev.fov || s.overlays !== prev.overlays || s.foldOver !== prev.foldOver) render();
  });
  render();
}
