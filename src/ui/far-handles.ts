/**
 * A warning in the status line when a handle is moved far outside the DEM. The project schema accepts coordinates
 * up to 10⁸ CRS units, so a slip of the keyboard (an extra zero, a longitude typed as a latitude) makes a valid
 * handle that drags the whole terrain towards a place where there is none; nothing else would say so.
 */
import type { Dem } from '../core/dem';
import type { Handle, Vec3 } from '../core/handle';
import { modelExtent } from '../core/extent';
import type { Store } from './store';

/** How far a point (CRS X, Y) lies outside the DEM's extent, in metres, and the extent itself (its longer side). */
export function distanceBeyondDem(dem: Pick<Dem, 'width' | 'height' | 'georef'>, X: number, Y: number): { beyond: number; extent: number } {
  const t = dem.georef.transform;
  // The point in grid units (columns, rows from the upper-left corner), so a rotated grid is measured along its sides.
  const det = t[1] * t[5] - t[2] * t[4];
  const dx = X - t[0], dy = Y - t[3];
  const col = (t[5] * dx - t[2] * dy) / det;
  const row = (-t[4] * dx + t[1] * dy) / det;
  const outCols = Math.max(0, -col, col - dem.width);
  const outRows = Math.max(0, -row, row - dem.height);
  const e = modelExtent(dem);
  return { beyond: Math.hypot(outCols * e.cell[0], outRows * e.cell[1]), extent: e.longer };
}

const km = (m: number) => `${(m / 1000).toLocaleString('en-US', { maximumFractionDigits: m < 100_000 ? 1 : 0 })} km`;

/** The sentence for the handles just moved far out (the first few named), or null when none was. */
export function farHandlesWarning(dem: Pick<Dem, 'width' | 'height' | 'georef'>, before: readonly Handle[], after: readonly Handle[]): string | null {
  const prev = new Map(before.map((h) => [h.id, h]));
  const far: Array<{ id: string; beyond: number }> = [];
  for (const h of after) {
    const p = prev.get(h.id);
    if (!p) continue;
    // Only the point that moved: a handle already far out is not reported again when something else changes.
    for (const which of ['to', 'from'] as const) {
      if (p[which] === h[which] || (p[which][0] === h[which][0] && p[which][1] === h[which][1])) continue;
      const d = distanceBeyondDem(dem, h[which][0], h[which][1]);
      if (d.beyond > d.extent) { far.push({ id: h.id, beyond: d.beyond }); break; }
    }
  }
  if (far.length === 0) return null;
  const most = Math.max(...far.map((f) => f.beyond));
  const names = far.length <= 3 ? far.map((f) => f.id).join(', ') : `${far.slice(0, 3).map((f) => f.id).join(', ')} and ${far.length - 3} more`;
  return far.length === 1
    ? `Handle ${names} is far outside the DEM: ${km(most)} beyond its edge, farther than the DEM is wide. Undo (Ctrl+Z) puts it back.`
    : `Handles ${names} are far outside the DEM: up to ${km(most)} beyond its edge, farther than the DEM is wide. Undo (Ctrl+Z) puts them back.`;
}

/** Watches the handles and says so in the status line whenever one is moved far outside the DEM, by any means. */
export function warnOfFarHandles(store: Store): void {
  store.subscribe((s, prev) => {
    if (s.handles === prev.handles || !s.dem || s.dem !== prev.dem) return;
    const warning = farHandlesWarning(s.dem, prev.handles, s.handles);
    if (warning === null) return;
    const said = s.status;
    // After the current action has finished: a command that reports its own result ("Moved 2 handles by …") does so
    // just after moving them, and the warning is added to its sentence rather than lost under it.
    queueMicrotask(() => {
      const now = store.getState().status;
      const text = now !== said && now !== '' && !now.includes(warning) ? `${now} ${warning}` : warning;
      if (text !== now) store.dispatch({ type: 'status', text });
    });
  });
}
