import { describe, it, expect } from 'vitest';
import { predictFloatRows } from '../../src/core/export/tiff-tags';
import { detectFoldOver } from '../../src/core/foldover';
import { kernelAvailable } from '../../src/core/deformation/kernel';
import { foldFlagsWasm, predictFloatRowsWasm } from '../../src/core/raster-passes';

let seed = 7;
const rnd = () => { seed = (seed * 16807) % 2147483647; return seed / 2147483647; };

describe('the raster passes in the kernel module (wasm/raster.ts) equal the JavaScript ones', () => {
  it('the module is there in Node (else these passes fall back on JavaScript, and this test would compare nothing)', () => {
    expect(kernelAvailable()).toBe(true);
  });

  it('the floating-point predictor: the same bytes for every width (whole and partial vectors of 16), rows and values', () => {
    for (const width of [1, 3, 4, 5, 15, 16, 17, 31, 32, 33, 100, 1024, 1029]) {
      for (const rows of [1, 2, 7]) {
        const v = new Float32Array(width * rows);
        for (let i = 0; i < v.length; i++) {
          const u = rnd();
          v[i] = u < 0.05 ? NaN : u < 0.1 ? -Infinity : u < 0.2 ? 0 : (rnd() - 0.5) * 10 ** Math.floor(rnd() * 12 - 4);
        }
        const bytes = new Uint8Array(v.buffer);
        const js = new Uint8Array(bytes.length), wasm = new Uint8Array(bytes.length).fill(0xaa);
        predictFloatRows(bytes, js, width, rows, false);
        expect(predictFloatRowsWasm(bytes, wasm, width, rows)).toBe(true);
        expect(Buffer.from(wasm).equals(Buffer.from(js)), `${width} × ${rows}`).toBe(true);
      }
    }
  });

  it('the predictor in chunks: a strip larger than the module passes it at once', () => {
    const width = 4099, rows = 300; // ~4.9 MB: more than one chunk of rows
    const v = new Float32Array(width * rows);
    for (let i = 0; i < v.length; i++) v[i] = Math.sin(i / 977) * 2000 + rnd();
    const bytes = new Uint8Array(v.buffer), js = new Uint8Array(bytes.length), wasm = new Uint8Array(bytes.length);
    predictFloatRows(bytes, js, width, rows, false);
    predictFloatRows(bytes, wasm, width, rows);
    expect(Buffer.from(wasm).equals(Buffer.from(js))).toBe(true);
  });

  it('the fold flags and counts: the same on random displacements, NaN cells, either orientation, in chunks', () => {
    for (const [W, H, t] of [[2, 2, [0, 30, 0, 0, 0, -30]], [17, 9, [5, 30, 0, 7, 0, 30]], [300, 1500, [0, 25, 3, 0, 2, -25]], [3000, 420, [0, 10, 0, 0, 0, -10]]] as const) {
      const n = W * H;
      const z = new Float32Array(n), dx = new Float32Array(n), dy = new Float32Array(n);
      for (let i = 0; i < n; i++) {
        z[i] = rnd() < 0.02 ? NaN : 1000 * rnd();
        dx[i] = (rnd() - 0.5) * 40; dy[i] = rnd() < 0.01 ? NaN : (rnd() - 0.5) * 40;
      }
      const grid = { width: W, height: H, transform: [...t] as [number, number, number, number, number, number], elevations: z };
      const d = { width: W, height: H, dx, dy, dz: new Float32Array(n) };
      const js = detectFoldOver(grid, d, false), wasm = detectFoldOver(grid, d);
      expect(js.foldedCells, `${W} × ${H}`).toBeGreaterThan(0);
      expect(wasm.foldedCells).toBe(js.foldedCells);
      expect(wasm.fraction).toBe(js.fraction);
      expect(Buffer.from(wasm.flags).equals(Buffer.from(js.flags))).toBe(true);
      expect(foldFlagsWasm(W, H, t, Math.sign(t[2] * t[4] - t[5] * t[1]), z, dx, dy, new Uint8Array((W - 1) * (H - 1)))!.folded).toBe(js.foldedCells);
    }
  });
});
