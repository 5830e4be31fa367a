/**
 * The WASM SIMD kernel (wasm/deform.ts) behind deformGrid: memory layout, weight parameters, row chunks, and the
 * float64 fix-up of grid points that (nearly) coincide with a control point. No DOM, no Node APIs: it runs in Node,
 * workers and, where the browser allows synchronous compilation (workers, or after preloadKernel()), the page.
 */
import type { ControlPoint } from '../handle';
import { displacementAt, type Displacement, type GridPoints } from './reference';
import type { DeformationParams } from './params';
import { KERNEL_WASM_BASE64 } from './kernel.wasm';

export interface KernelExports {
  memory: WebAssembly.Memory;
  heapBase(): number;
  setLayout(...a: number[]): void;
  setShift(sx: number, sy: number): void;
  setWeights(...a: number[]): void;
  idw(mode: number, Z: number, OX: number, OY: number, OZ: number, FL: number, width: number, rows: number,
    a0: number, a1: number, a2: number, a3: number, a5: number): number;
  mls(hm: number, zm: number, Z: number, OX: number, OY: number, OZ: number, FL: number, width: number, rows: number,
    a0: number, a1: number, a2: number, a3: number, a5: number): number;
  /** wasm/raster.ts (src/core/raster-passes.ts). */
  predictFloat(src: number, dst: number, width: number, rows: number): void;
  foldCells(Z: number, DX: number, DY: number, FLAGS: number, W: number, rows: number,
    a1: number, a2: number, a4: number, a5: number, orientation: number): number;
  foldValid(): number;
}

/** Squared distance (m²) under which the float32 kernel hands a grid point to the float64 reference: safely above
 *  float32's error on d² at model-space magnitudes, far below any real grid spacing. */
const CANDIDATE_EPS2 = 1e-6;
/** Most horizontal handles for which MLS precomputes its per-origin moment tables (4 × 256² floats = 1 MiB). */
const MAX_TABLE_HANDLES = 256;
/** Rows per kernel call: bounds the WASM memory to a few MB whatever the grid size. */
const CHUNK_POINTS = 1 << 15;
/** Bytes of one handle record and of one MLS moment record (wasm/deform.ts). */
const REC_SIZE = 48, TAB_SIZE = 16;
/** Thresholds beyond this are clamped: the kernel clamps weights at 2^126, and anything above is a candidate. */
const MAX_THRESHOLD = 2 ** 100;

/** Counters for tests and the benchmark: grid points handed to the float64 reference. */
export const kernelStats = { flagged: 0 };

let compiled: WebAssembly.Module | null | undefined;

function decode(b64: string): Uint8Array {
  const bin = atob(b64);
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out;
}

function moduleSync(): WebAssembly.Module | null {
  if (compiled !== undefined) return compiled;
  try {
    compiled = new WebAssembly.Module(decode(KERNEL_WASM_BASE64) as BufferSource);
  } catch {
    // No WASM SIMD, or a browser main thread that refuses synchronous compilation of modules this size.
    compiled = null;
  }
  return compiled;
}

/** Compiles the kernel asynchronously (what a browser main thread needs before deformGrid can use it). */
export async function preloadKernel(): Promise<boolean> {
  if (compiled) return true;
  try {
    compiled = await WebAssembly.compile(decode(KERNEL_WASM_BASE64) as BufferSource);
  } catch {
    compiled = null;
  }
  return compiled !== null;
}

let instance: KernelExports | null = null;

function kernel(): KernelExports | null {
  if (instance) return instance;
  const m = moduleSync();
  if (!m) return null;
  instance = new WebAssembly.Instance(m, { env: { abort: () => { throw new Error('deformation kernel aborted'); } } })
    .exports as unknown as KernelExports;
  return instance;
}

/** The kernel module's exports, its raster passes included (src/core/raster-passes.ts); null where there is no
 *  kernel (no WASM SIMD, or a page that has not called preloadKernel). */
export function kernelExports(): KernelExports | null {
  return kernel();
}

export function kernelAvailable(): boolean {
  return kernel() !== null;
}

/** Whether the kernel can evaluate this grid: its rows must be axis-aligned in model space (y constant along a row),
 *  which holds for every north-up (or south-up) raster; rotated geotransforms go to the reference. */
export function kernelSupports(g: GridPoints): boolean {
  return g.transform[4] === 0 && kernel() !== null;
}

interface WeightSetup { mode: number; invR: number; e: number; logL2: number; L: number; LinvR: number; cw: number; thr: number }

/** Weight mode and float32-friendly parameters of one component (see the modes in wasm/deform.ts). */
function weightSetup(e: number, R: number | null, Lglobal: number): WeightSetup {
  const general = e !== 2;
  const radius = R !== null;
  const mode = (radius ? 1 : 0) + (general ? 2 : 0);
  const T = CANDIDATE_EPS2;
  // Modes 2 and 3 normalise distances by L, so exp2/log2 arguments stay small; modes 0 and 1 need no scale.
  const L = general ? (radius ? R! / 4 : Lglobal) : 1;
  let cw = 0, thr: number;
  if (mode === 0) thr = 1 / T;
  else if (mode === 1) { cw = R! ** -2; thr = (1 / Math.sqrt(T) - 1 / R!) ** 2; }
  else if (mode === 2) thr = (T / (L * L)) ** (-e / 2);
  else { cw = (L / R!) ** e; thr = (L / Math.sqrt(T) - L / R!) ** e; }
  return {
    mode, invR: radius ? 1 / R! : 0, e, logL2: Math.log2(L * L), L, LinvR: radius ? L / R! : 0, cw,
    thr: Math.min(thr, MAX_THRESHOLD),
  };
}

/** Per grid point, a horizontal offset (m, model space) at which to evaluate instead of the grid point itself: the
 *  fold-free steps evaluate each step where the earlier steps took the point. Indexed like the grid's elevations. */
export interface GridShift { dx: Float32Array; dy: Float32Array }

/**
 * Evaluates rows [row0, row1) of the grid into out (full-grid arrays), with the kernel. The caller has checked
 * kernelSupports(g) and that cps is not empty.
 */
export function kernelRows(g: GridPoints, cps: readonly ControlPoint[], params: DeformationParams, out: Displacement,
  row0: number, row1: number, shift?: GridShift, scaleOf: GridPoints = g): void {
  const k = kernel();
  if (!k) throw new Error('The deformation kernel is not available here.');
  // Non-vertical handles first: the kernel's horizontal part runs over [0, nH), the vertical over [0, nA).
  const order = cps.map((_, i) => i).sort((i, j) => Number(cps[i].kind === 'vertical') - Number(cps[j].kind === 'vertical'));
  const nA = order.length;
  const nH = order.filter((i) => cps[i].kind !== 'vertical').length;
  const radials = order.map((i, pos) => [i, pos]).filter(([i]) => cps[i].kind === 'radial' && cps[i].radius > 0 && cps[i].strength !== 0);
  const nR = radials.length;

  const W = g.width;
  const chunkRows = Math.max(1, Math.min(row1 - row0, Math.floor(CHUNK_POINTS / W)));
  const chunkPts = chunkRows * W + 32;

  // Layout (wasm/deform.ts): 16-byte aligned blocks.
  let p = (k.heapBase() + 15) & ~15;
  const take = (bytes: number) => { const at = p; p = (p + bytes + 15) & ~15; return at; };
  const REC = take(REC_SIZE * nA);
  const RI = take(4 * nR), RK = take(4 * nR), RS = take(4 * nR), TMP = take(4 * 16), WB = take(32 * nH);
  // MLS moments about every possible origin handle, when that table is small (nH² records); else scratch for nH.
  const tables = params.method === 'mls' && nH <= MAX_TABLE_HANDLES;
  const TABS = take(TAB_SIZE * (tables ? nH * nH : nH));
  const Z = take(4 * chunkPts), OX = take(4 * chunkPts), OY = take(4 * chunkPts), OZ = take(4 * chunkPts);
  const FL = take(4 * chunkPts);
  const SX = shift ? take(4 * chunkPts) : 0, SY = shift ? take(4 * chunkPts) : 0;
  const need = p + 64;
  if (k.memory.buffer.byteLength < need) k.memory.grow(Math.ceil((need - k.memory.buffer.byteLength) / 65536));
  const buf = k.memory.buffer;
  const f64 = new Float64Array(buf), f32 = new Float32Array(buf), i32 = new Int32Array(buf);

  order.forEach((ci, pos) => {
    const c = cps[ci];
    const r8 = (REC + REC_SIZE * pos) / 8, r4 = r8 * 2;
    f64[r8] = c.p[0]; f64[r8 + 5] = c.p[1];
    const hi = Math.fround(c.p[2]);
    f32[r4 + 3] = hi; f32[r4 + 4] = c.p[2] - hi;
    f32[r4 + 5] = c.q[0] - c.p[0]; f32[r4 + 6] = c.q[1] - c.p[1]; f32[r4 + 7] = c.q[2] - c.p[2];
  });
  if (tables) {
    for (let o = 0; o < nH; o++) {
      const ox = f64[(REC + REC_SIZE * o) / 8], oy = f64[(REC + REC_SIZE * o) / 8 + 5];
      for (let i = 0; i < nH; i++) {
        const r8 = (REC + REC_SIZE * i) / 8, t4 = (TABS + TAB_SIZE * (o * nH + i)) / 4;
        const x = f64[r8] - ox, y = f64[r8 + 5] - oy, dx = f32[r8 * 2 + 5], dy = f32[r8 * 2 + 6];
        f32[t4] = x; f32[t4 + 1] = y; f32[t4 + 2] = x * (x + dx) + y * (y + dy); f32[t4 + 3] = x * dy - y * dx;
      }
    }
  }
  radials.forEach(([ci, pos], r) => {
    const c = cps[ci];
    i32[RI / 4 + r] = pos; f32[RK / 4 + r] = c.strength; f32[RS / 4 + r] = 1 / (c.radius * c.radius);
  });
  k.setLayout(REC, TABS, tables ? 1 : 0, RI, RK, RS, TMP, WB, nH, nA, nR);
  k.setShift(SX, SY);

  const a = g.transform;
  const R = params.influenceRadius;
  // Normalising length for general exponents: a typical handle distance, a quarter of the grid's diagonal.
  // (scaleOf: the grid whose size sets it, when g is a band of it, so that every band weighs alike.)
  const diag = Math.hypot(scaleOf.width * scaleOf.transform[1], scaleOf.height * scaleOf.transform[5]);
  const Lg = Math.max(diag / 4, 1);
  const z = weightSetup(params.exponent, R, Lg);
  const h = params.method === 'mls' ? weightSetup(2 * params.alpha, R, Lg) : z;
  k.setWeights(h.invR, h.e, h.logL2, h.L, h.LinvR, h.cw, h.thr, z.invR, z.e, z.logL2, z.L, z.LinvR, z.cw, z.thr);

  for (let r = row0; r < row1; r += chunkRows) {
    const rows = Math.min(chunkRows, row1 - r);
    const n = rows * W, start = r * W;
    f32.set(g.elevations.subarray(start, start + n), Z / 4);
    if (shift) { f32.set(shift.dx.subarray(start, start + n), SX / 4); f32.set(shift.dy.subarray(start, start + n), SY / 4); }
    const a0 = a[0] + r * a[2], a3 = a[3] + r * a[5];
    const flagged = params.method === 'mls'
      ? k.mls(h.mode, z.mode, Z, OX, OY, OZ, FL, W, rows, a0, a[1], a[2], a3, a[5])
      : k.idw(z.mode, Z, OX, OY, OZ, FL, W, rows, a0, a[1], a[2], a3, a[5]);
    out.dx.set(f32.subarray(OX / 4, OX / 4 + n), start);
    out.dy.set(f32.subarray(OY / 4, OY / 4 + n), start);
    out.dz.set(f32.subarray(OZ / 4, OZ / 4 + n), start);
    // Candidates for coincidence (a control point within ~1 mm): exactly what the reference gives.
    kernelStats.flagged += flagged;
    for (let f = 0; f < flagged; f++) {
      const i = start + i32[FL / 4 + f];
      if (g.elevations[i] !== g.elevations[i]) continue;
      const col = i % W, row = (i - col) / W;
      const sx = shift ? shift.dx[i] : 0, sy = shift ? shift.dy[i] : 0;
      const d = displacementAt([a[0] + col * a[1] + row * a[2] + sx, a[3] + col * a[4] + row * a[5] + sy, g.elevations[i]], cps, params);
      out.dx[i] = d[0]; out.dy[i] = d[1]; out.dz[i] = d[2];
    }
  }
}
