/**
 * Everything a shader needs to reproduce bendPoint: the float32 table (an RGBA32F texture of `samples` texels) and
 * these uniforms. docs/bending.md gives the GLSL that uses them.
 */
import type { BendingTable } from './table';

export interface BendingUniforms {
  /** 0 = skip the bending pass (it is the identity), 1 = apply it. */
  enabled: number;
  axis: [number, number];
  across: [number, number];
  /** s = dot(xy, axis) − sMin. */
  sMin: number;
  /** t = dot(xy, across) − tMid. */
  tMid: number;
  /** L: the extent length along the axis. */
  length: number;
  /** h = z − base. */
  base: number;
  /** Table spacing L/(samples − 1) and the number of rows. */
  step: number;
  samples: number;
  exaggerationForeground: number;
  exaggerationBackground: number;
  /** 1/(2R), or 0 without horizon curvature. */
  horizonK: number;
}

export function bendingUniforms(tb: BendingTable): BendingUniforms {
  const f = tb.frame, R = tb.bending.horizon.radius;
  return {
    enabled: tb.identity ? 0 : 1,
    axis: [f.axis[0], f.axis[1]], across: [f.across[0], f.across[1]],
    sMin: f.sMin, tMid: (f.tMin + f.tMax) / 2, length: f.length, base: f.base,
    step: tb.step, samples: tb.samples,
    exaggerationForeground: tb.bending.exaggeration.foreground, exaggerationBackground: tb.bending.exaggeration.background,
    horizonK: R === null ? 0 : 1 / (2 * R),
  };
}
