/**
 * Typed transforms of a selection of handles, as Blender's R and G take typed values: rotate the targets by an angle
 * about a pivot, or move them by offsets in metres. They work in model space (metres, x east, y north, z up), so an
 * angle is an angle on the ground whatever the DEM's CRS (degrees of longitude are not metres); the results are
 * handle targets in the DEM's CRS again. Only targets move: a handle's origin is where it took the terrain from.
 * Vertical handles only move up and down, so a rotation leaves them where they are and a move keeps only its Δz.
 */
import { modelToHandleCoords, toControlPoint, type Handle, type Vec3 } from './handle';
import type { ModelSpace } from './model-space';

export type Pivot = { kind: 'centre' } | { kind: 'handle'; id: string };

/** Model-space targets of the selected handles. */
function targets(handles: readonly Handle[], ids: ReadonlySet<string>, ms: ModelSpace): Array<{ h: Handle; q: Vec3 }> {
  return handles.filter((h) => ids.has(h.id)).map((h) => ({ h, q: toControlPoint(h, ms).q }));
}

/** Where a rotation turns about (model space, horizontal): the mean of the selected targets, or one handle's target. */
export function pivotPoint(handles: readonly Handle[], ids: ReadonlySet<string>, pivot: Pivot, ms: ModelSpace): [number, number] | null {
  const sel = targets(handles, ids, ms);
  if (pivot.kind === 'handle') {
    const h = handles.find((x) => x.id === pivot.id);
    if (!h) return null;
    const q = toControlPoint(h, ms).q;
    return [q[0], q[1]];
  }
  const turning = sel.filter((s) => s.h.kind !== 'vertical');
  if (turning.length === 0) return null;
  return [turning.reduce((a, s) => a + s.q[0], 0) / turning.length, turning.reduce((a, s) => a + s.q[1], 0) / turning.length];
}

/** The moves that turn the selected handles' targets by `degrees` (counter-clockwise seen from above) about `pivot`. */
export function rotateTargets(handles: readonly Handle[], ids: ReadonlySet<string>, degrees: number, pivot: Pivot, ms: ModelSpace): Array<{ id: string; to: Vec3 }> {
  const c = pivotPoint(handles, ids, pivot, ms);
  if (!c || !Number.isFinite(degrees)) return [];
  const a = (degrees * Math.PI) / 180, cos = Math.cos(a), sin = Math.sin(a);
  return targets(handles, ids, ms).filter((s) => s.h.kind !== 'vertical').map(({ h, q }) => {
    const dx = q[0] - c[0], dy = q[1] - c[1];
    return { id: h.id, to: modelToHandleCoords(ms, [c[0] + cos * dx - sin * dy, c[1] + sin * dx + cos * dy, q[2]]) };
  });
}

/** The moves that shift the selected handles' targets by (east, north, up) metres; vertical handles take only `up`. */
export function moveTargets(handles: readonly Handle[], ids: ReadonlySet<string>, offset: Vec3, ms: ModelSpace): Array<{ id: string; to: Vec3 }> {
  if (!offset.every(Number.isFinite)) return [];
  return targets(handles, ids, ms).map(({ h, q }) => {
    const to = modelToHandleCoords(ms, h.kind === 'vertical' ? [q[0], q[1], q[2] + offset[2]] : [q[0] + offset[0], q[1] + offset[1], q[2] + offset[2]]);
    return { id: h.id, to: h.kind === 'vertical' ? [h.from[0], h.from[1], to[2]] : to };
  });
}

/** What a drag has done so far, for the live readout: horizontal distance and Δz of the grabbed handle's target. */
export function dragReadout(from: Vec3, to: Vec3): { distance: number; dz: number } {
  return { distance: Math.hypot(to[0] - from[0], to[1] - from[1]), dz: to[2] - from[2] };
}
