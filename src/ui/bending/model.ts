/**
 * The bending edits the panel, the curve editor and the axis arrow make, as pure functions of the state: each
 * returns a new Bending (Bending values are treated as immutable, the core caches compiled tables by identity).
 */
import {
  BENDING_PRESETS, bendingFrame, DEFAULT_BENDING, directionFromView, isFlatBending, MAX_BENDING_ANGLE,
  type Bending, type BendingCurvePoint, type BendingFrame, type BendingPresetName,
} from '../../core/bending';
import { gridPointsFor } from '../../core/deformation/grid';
import { modelSpaceFor } from '../../core/model-space';
import type { CameraState } from '../../render/contract';
import type { AppState } from '../store';

/** Distances of neighbouring curve points stay at least this fraction of the extent apart (strictly increasing). */
const MIN_GAP = 1e-4;

const frames = new WeakMap<object, BendingFrame>();
/** The finest level's lowest elevation, per DEM: the one costly part of a frame, the same for every axis. */
const bases = new WeakMap<object, number>();

/**
 * The frame of the FINEST level (so every pyramid level bends alike), in the model space of the level shown (the
 * one the view and the handles use). Cached per DEM pair and axis.
 */
export function frameFor(s: Pick<AppState, 'fullDem' | 'dem'>, b: Bending): BendingFrame | null {
  if (!s.fullDem || !s.dem) return null;
  const hit = frames.get(s.dem);
  if (hit && hit.direction === b.axis.direction) return hit;
  const grid = gridPointsFor(s.fullDem, modelSpaceFor(s.dem));
  let base = bases.get(s.fullDem);
  if (base === undefined) { base = bendingFrame(grid, b).base; bases.set(s.fullDem, base); }
  const f = bendingFrame(grid, b, { base });
  frames.set(s.dem, f);
  return f;
}

/** The axis follows the camera until the cartographer sets it (the untouched default bending). */
export function followsCamera(b: Bending): boolean {
  return b === DEFAULT_BENDING;
}

/** The camera's viewing direction projected onto the ground, as an axis azimuth (0 when looking straight down). */
export function cameraDirection(c: CameraState): number {
  const d = directionFromView([c.target[0] - c.position[0], c.target[1] - c.position[1], c.target[2] - c.position[2]]);
  return d === null ? 0 : roundDirection(d);
}

export function roundDirection(d: number): number {
  const r = Math.round(((d % 360) + 360) % 360 * 10) / 10;
  return r >= 360 ? 0 : r;
}

/** The effective axis azimuth: the bending's own, or the camera's while it follows the camera. */
export function axisDirection(b: Bending, camera: CameraState): number {
  return followsCamera(b) ? cameraDirection(camera) : b.axis.direction;
}

export function applyPreset(s: Pick<AppState, 'fullDem' | 'dem'>, b: Bending, name: BendingPresetName, camera: CameraState): Bending | null {
  const direction = axisDirection(b, camera);
  const frame = frameFor(s, { ...b, axis: { direction } });
  if (!frame) return null;
  return BENDING_PRESETS[name](frame);
}

/**
 * A new axis direction. Curve distances are metres from the foreground edge, which moves with the axis, so they are
 * rescaled to the new extent length to keep the curve's shape on the terrain.
 */
export function withDirection(s: Pick<AppState, 'fullDem' | 'dem'>, b: Bending, direction: number, camera: CameraState): Bending {
  const d = roundDirection(direction);
  const old = frameFor(s, { ...b, axis: { direction: axisDirection(b, camera) } });
  const next = frameFor(s, { ...b, axis: { direction: d } });
  const k = old && next ? next.length / old.length : 1;
  return { ...b, axis: { direction: d }, curve: b.curve.map((p) => ({ distance: p.distance * k, angle: p.angle })) };
}

export function withExaggeration(b: Bending, which: 'foreground' | 'background', v: number): Bending {
  return { ...b, exaggeration: { ...b.exaggeration, [which]: v } };
}

export function withHorizon(b: Bending, radius: number | null): Bending {
  return { ...b, horizon: { radius } };
}

export function withCurve(b: Bending, curve: BendingCurvePoint[]): Bending {
  return { ...b, curve };
}

const clampAngle = (a: number) => Math.max(-MAX_BENDING_ANGLE, Math.min(MAX_BENDING_ANGLE, a));

/** Inserts a point in distance order; null when one already sits (within the minimum gap) at that distance. */
export function addCurvePoint(curve: readonly BendingCurvePoint[], p: BendingCurvePoint, length: number): { curve: BendingCurvePoint[]; index: number } | null {
  const gap = MIN_GAP * length;
  const pt = { distance: Math.max(0, p.distance), angle: clampAngle(p.angle) };
  if (curve.some((q) => Math.abs(q.distance - pt.distance) < gap)) return null;
  const index = curve.filter((q) => q.distance < pt.distance).length;
  return { curve: [...curve.slice(0, index), pt, ...curve.slice(index)], index };
}

/** Moves point i, kept strictly between its neighbours so the order (and the schema's rule) holds. */
export function moveCurvePoint(curve: readonly BendingCurvePoint[], i: number, p: BendingCurvePoint, length: number): BendingCurvePoint[] {
  const gap = MIN_GAP * length;
  const lo = i > 0 ? curve[i - 1].distance + gap : 0;
  const hi = i < curve.length - 1 ? curve[i + 1].distance - gap : Infinity;
  const distance = Math.min(Math.max(p.distance, lo), hi);
  return curve.map((q, j) => (j === i ? { distance, angle: clampAngle(p.angle) } : q));
}

export function removeCurvePoint(curve: readonly BendingCurvePoint[], i: number): BendingCurvePoint[] {
  return curve.filter((_, j) => j !== i);
}

export { isFlatBending };
