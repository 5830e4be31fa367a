/**
 * Handles are what the cartographer places and drags; control points are the same handles in model space, which is
 * what the deformation consumes. Projects store handles in the DEM's own CRS (degrees for a geographic CRS) so they
 * keep their meaning across pyramid levels and tools; see docs/project-format.md.
 */
import { type ModelSpace, crsToModel, modelToCrs } from './model-space';

export type Vec3 = [number, number, number];

export type HandleKind = 'point' | 'vertical' | 'radial';

export interface Handle {
  id: string;
  kind: HandleKind;
  /** Where the handle sits on the undeformed terrain: CRS X, CRS Y, elevation in metres. */
  from: Vec3;
  /** Where it is dragged to, same units. */
  to: Vec3;
  /** Radial handles only: radius of influence in metres of model space. */
  radius?: number;
  /** Radial handles only: > 0 repels, < 0 attracts; see RADIAL_STRENGTH_LIMIT. */
  strength?: number;
}

/** A handle in model space: p is the control point's original position, q its target. */
export interface ControlPoint {
  kind: HandleKind;
  p: Vec3;
  q: Vec3;
  /** Radial handles: radius in metres (0 for other kinds). */
  radius: number;
  /** Radial handles: strength (0 for other kinds). */
  strength: number;
}

export function toControlPoint(h: Handle, ms: ModelSpace): ControlPoint {
  const [px, py] = crsToModel(ms, h.from[0], h.from[1]);
  let [qx, qy] = crsToModel(ms, h.to[0], h.to[1]);
  // A vertical handle moves only in z, whatever its stored `to` says horizontally.
  if (h.kind === 'vertical') { qx = px; qy = py; }
  return {
    kind: h.kind,
    p: [px, py, h.from[2]],
    q: [qx, qy, h.to[2]],
    radius: h.kind === 'radial' ? (h.radius ?? 0) : 0,
    strength: h.kind === 'radial' ? (h.strength ?? 0) : 0,
  };
}

export function toControlPoints(handles: readonly Handle[], ms: ModelSpace): ControlPoint[] {
  return handles.map((h) => toControlPoint(h, ms));
}

/** Model-space position back to CRS coordinates, for storing an edited handle. */
export function modelToHandleCoords(ms: ModelSpace, v: Vec3): Vec3 {
  const [X, Y] = modelToCrs(ms, v[0], v[1]);
  return [X, Y, v[2]];
}
