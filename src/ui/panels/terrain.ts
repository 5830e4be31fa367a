/** The "Terrain" panel: how the DEM is prepared for the view and the exports. Its one choice, "Fill voids at the
 *  edges too", is part of the project (dem.fillVoids) and so also decides what the downloads contain. */
import type { AppState, Store } from '../store';
import { setFillVoids } from '../loading';
import { pyramidLevel } from '../../core/pyramid';
import { borderVoids } from '../../core/voids';
import { fmtInt } from '../format';
import { checkField, h } from './fields';

export const FILL_VOIDS_LABEL = 'Fill voids at the edges too';
export const FILL_VOIDS_HINT =
  'Cells without data (voids) that are enclosed by data are always filled smoothly from their surroundings. ' +
  'Voids that reach the DEM\'s edge, such as the nodata collar of a reprojected DEM, are left empty: not drawn, ' +
  'holes in the glTF, nodata in the GeoTIFFs. Tick this to fill them too, with smooth terrain that no data ' +
  'supports. Saved with the project; the downloads follow it.';

/** Void cells of the level shown that reach the DEM's edge (what the choice fills), counted on the DEM as read. */
function edgeVoids(s: AppState): number {
  if (!s.fullDem) return 0;
  const d = pyramidLevel(s.fullDem, s.level);
  const m = borderVoids(d.elevations, d.width, d.height);
  let n = 0;
  for (let i = 0; i < m.length; i++) n += m[i];
  return n;
}

export function buildTerrainPanel(store: Store, root: HTMLElement): void {
  const box = h('input', { id: 'fill-voids' });
  box.addEventListener('change', () => setFillVoids(store, box.checked));
  const note = h('p', { id: 'edge-voids', class: 'folded', 'aria-live': 'polite' });
  root.append(checkField(FILL_VOIDS_LABEL, FILL_VOIDS_HINT, box), note);

  const render = (s: AppState, countChanged: boolean) => {
    box.checked = s.fillVoids;
    box.disabled = s.fullDem === null;
    if (!countChanged) return;
    const n = edgeVoids(s);
    const cells = s.dem ? s.dem.width * s.dem.height : 1;
    const pct = (100 * n) / cells;
    note.textContent = !s.fullDem ? '' : n === 0
      ? 'No voids reach the edge at this level.'
      : `${fmtInt(n)} cells without data (${pct < 0.1 ? pct.toFixed(2) : pct.toFixed(1)} %) reach the edge at this level; ${s.fillVoids ? 'they are filled' : 'they are left empty'}.`;
  };
  store.subscribe((s, prev) => {
    if (s.fillVoids !== prev.fillVoids || s.fullDem !== prev.fullDem || s.dem !== prev.dem) render(s, s.fullDem !== prev.fullDem || s.level !== prev.level || s.fillVoids !== prev.fillVoids);
  });
  render(store.getState(), true);
}
