/**
 * The floating-point predictor and the fold-over count by the kernel's module (wasm/raster.ts), with the JavaScript
 * versions (src/core/export/tiff-tags.ts, src/core/foldover.ts) where it is not there. An export runs each of them
 * once over every cell, and a JavaScript loop that runs once runs mostly before V8 has optimised it: on a 1 M-cell
 * export each took 60–75 ms of the main thread, where the module, compiled before, takes a few. Same bytes, same
 * flags (tests/unit/raster-passes.test.ts).
 */
import { kernelExports, type KernelExports } from './deformation/kernel';

/** Bytes of the module's memory these passes use at most (by chunks of rows), beside what the kernel reserves. */
const CHUNK_BYTES = 1 << 22;

/** The module's exports and a 16-byte-aligned scratch start with `bytes` room after it, or null without a module. */
function scratch(bytes: number): { k: KernelExports; at: number } | null {
  const k = kernelExports();
  if (!k) return null;
  const at = (k.heapBase() + 15) & ~15, need = at + bytes + 64;
  if (k.memory.buffer.byteLength < need) k.memory.grow(Math.ceil((need - k.memory.buffer.byteLength) / 65536));
  return { k, at };
}

/** predictFloatRows (tiff-tags.ts) by the module: false where there is none (nothing written). */
export function predictFloatRowsWasm(bytes: Uint8Array, out: Uint8Array, width: number, rows: number): boolean {
  const rowBytes = width * 4;
  const chunkRows = Math.max(1, Math.min(rows, Math.floor(CHUNK_BYTES / (2 * rowBytes))));
  const m = scratch(2 * chunkRows * rowBytes);
  if (!m) return false;
  const src = m.at, dst = (src + chunkRows * rowBytes + 15) & ~15;
  for (let r = 0; r < rows; r += chunkRows) {
    const n = Math.min(chunkRows, rows - r) * rowBytes;
    const mem = new Uint8Array(m.k.memory.buffer);
    mem.set(bytes.subarray(r * rowBytes, r * rowBytes + n), src);
    m.k.predictFloat(src, dst, width, Math.min(chunkRows, rows - r));
    out.set(mem.subarray(dst, dst + n), r * rowBytes);
  }
  return true;
}

/** The cells' fold flags (1 = folded) of a W × H vertex grid into `flags` ((W − 1) × (H − 1)), as detectFoldOver's
 *  loop sets them, by the module; the folded and the valid cells, or null where there is no module. */
export function foldFlagsWasm(W: number, H: number, a: readonly number[], orientation: number, z: Float32Array,
  dx: Float32Array, dy: Float32Array, flags: Uint8Array): { folded: number; valid: number } | null {
  const cw = W - 1, ch = H - 1;
  const chunkRows = Math.max(1, Math.min(ch, Math.floor(CHUNK_BYTES / (13 * W)) - 1));
  const band = (chunkRows + 1) * W * 4;
  const m = scratch(3 * band + chunkRows * cw + 64);
  if (!m) return null;
  const Z = m.at, DX = Z + band, DY = DX + band, FL = DY + band;
  let folded = 0, valid = 0;
  for (let r = 0; r < ch; r += chunkRows) {
    const rows = Math.min(chunkRows, ch - r), v0 = r * W, v1 = (r + rows + 1) * W;
    const f32 = new Float32Array(m.k.memory.buffer);
    f32.set(z.subarray(v0, v1), Z / 4); f32.set(dx.subarray(v0, v1), DX / 4); f32.set(dy.subarray(v0, v1), DY / 4);
    folded += m.k.foldCells(Z, DX, DY, FL, W, rows, a[1], a[2], a[4], a[5], orientation);
    valid += m.k.foldValid();
    flags.set(new Uint8Array(m.k.memory.buffer, FL, rows * cw), r * cw);
  }
  return { folded, valid };
}
