/**
 * The deformation for export and the CLI: the fast path of docs/deformation.md. Browser-safe (no Node APIs); the
 * multi-threaded Node variant is parallel-node.ts.
 */
import type { ControlPoint } from '../handle';
import { deformGridReference, type Displacement, type GridPoints } from './reference';
import type { DeformationParams } from './params';
import { kernelRows, kernelSupports } from './kernel';

export type { Displacement, GridPoints } from './reference';
export { displacementAt, deformGridReference } from './reference';
export { preloadKernel, kernelAvailable } from './kernel';

export function emptyDisplacement(width: number, height: number, make: (n: number) => Float32Array = (n) => new Float32Array(n)): Displacement {
  const n = width * height;
  return { width, height, dx: make(n), dy: make(n), dz: make(n) };
}

/**
 * Rows [row0, row1) of the displacement into `out`. The kernel (WASM SIMD, float32) where it can run; otherwise —
 * no WASM SIMD, a browser main thread before preloadKernel(), or a rotated grid — the float64 reference.
 */
export function deformRowsInto(g: GridPoints, cps: readonly ControlPoint[], params: DeformationParams, out: Displacement,
  row0: number, row1: number): void {
  const W = g.width;
  if (cps.length === 0) {
    for (let i = row0 * W; i < row1 * W; i++) {
      const v = g.elevations[i] === g.elevations[i] ? 0 : NaN;
      out.dx[i] = v; out.dy[i] = v; out.dz[i] = v;
    }
    return;
  }
  if (kernelSupports(g)) { kernelRows(g, cps, params, out, row0, row1); return; }
  const t = g.transform;
  const part: GridPoints = {
    width: W, height: row1 - row0, elevations: g.elevations.subarray(row0 * W, row1 * W),
    transform: [t[0] + row0 * t[2], t[1], t[2], t[3] + row0 * t[5], t[4], t[5]],
  };
  const d = deformGridReference(part, cps, params);
  out.dx.set(d.dx, row0 * W); out.dy.set(d.dy, row0 * W); out.dz.set(d.dz, row0 * W);
}

/** The displacement of every grid point, single thread. Matches deformGridReference to float32 accuracy. */
export function deformGrid(grid: GridPoints, cps: readonly ControlPoint[], params: DeformationParams): Displacement {
  const out = emptyDisplacement(grid.width, grid.height);
  deformRowsInto(grid, cps, params, out, 0, grid.height);
  return out;
}
