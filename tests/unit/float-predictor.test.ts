/** predictFloatRows (src/core/export/tiff-tags.ts): the word-at-a-time path gives the byte path's bytes. */
import { describe, it, expect } from 'vitest';
import { predictFloatRows } from '../../src/core/export/tiff-tags';

/** The same bytes at an offset of 1 within a buffer, so that the byte path runs (the word path needs alignment). */
function unaligned(bytes: Uint8Array): Uint8Array {
  const b = new Uint8Array(bytes.length + 1).subarray(1);
  b.set(bytes);
  return b;
}

describe('floating-point predictor', () => {
  it('gives the same bytes a word at a time as byte by byte, for any values', () => {
    let seed = 7;
    const rnd = () => { seed = (seed * 1103515245 + 12345) >>> 0; return seed / 2 ** 32; };
    for (const [width, rows] of [[4, 1], [8, 3], [64, 5], [1712, 2]]) {
      const values = new Float32Array(width * rows);
      for (let i = 0; i < values.length; i++) {
        const k = rnd();
        values[i] = k < 0.1 ? Number.NaN : k < 0.2 ? -3.4028235e38 : k < 0.3 ? 0 : (rnd() - 0.5) * 10 ** Math.floor(rnd() * 12 - 4);
      }
      const bytes = new Uint8Array(values.buffer);
      const byWord = new Uint8Array(bytes.length), byByte = unaligned(new Uint8Array(bytes.length));
      predictFloatRows(bytes, byWord, width, rows);
      predictFloatRows(unaligned(bytes), byByte, width, rows);
      expect(Buffer.from(byWord).equals(Buffer.from(byByte)), `${width} × ${rows}`).toBe(true);
      // And it is a real predictor: not the input.
      expect(Buffer.from(byWord).equals(Buffer.from(bytes))).toBe(false);
    }
  });
});
