/**
 * The PNG download's file (src/ui/downloads/png-file.ts): the DPI is written as a pHYs chunk that PNG readers
 * (fast-png's decoder, with CRC checks) read back as pixels per metre = round(dpi / 0.0254), placed after IHDR and
 * before the image data, replacing any pHYs already there; the pixels are untouched.
 */
import { decode, encode } from 'fast-png';
import { describe, expect, it } from 'vitest';
import { crc32 } from '../../src/core/crc32';
import { encodePng, pixelsPerMetre, withDpi } from '../../src/ui/downloads/png-file';

const W = 5, H = 3;
const pixels = () => {
  const data = new Uint8ClampedArray(W * H * 4);
  for (let i = 0; i < data.length; i++) data[i] = (i * 37) & 0xff;
  return data;
};

/** The chunks of a PNG in file order: type and data, each one's stored CRC checked. */
function chunks(png: Uint8Array): Array<{ type: string; data: Uint8Array }> {
  const v = new DataView(png.buffer, png.byteOffset, png.byteLength);
  const out: Array<{ type: string; data: Uint8Array }> = [];
  for (let at = 8; at < png.length;) {
    const len = v.getUint32(at);
    const type = String.fromCharCode(...png.subarray(at + 4, at + 8));
    expect(v.getUint32(at + 8 + len), `CRC of ${type}`).toBe(crc32(png.subarray(at + 4, at + 8 + len)));
    out.push({ type, data: png.subarray(at + 8, at + 8 + len) });
    at += 12 + len;
  }
  return out;
}

describe('PNG resolution (pHYs)', () => {
  it('states 300 DPI as 11811 pixels per metre, which a reader decodes with its CRC checked', () => {
    expect(pixelsPerMetre(300)).toBe(11811);
    expect(pixelsPerMetre(72)).toBe(2835);
    const png = encodePng({ width: W, height: H, data: pixels() }, 300);
    const img = decode(png, { checkCrc: true });
    expect(img.resolution).toEqual({ x: 11811, y: 11811, unit: 1 });
    expect([img.width, img.height]).toEqual([W, H]);
    expect(Array.from(img.data)).toEqual(Array.from(pixels()));
  });

  it('puts the chunk right after IHDR, before the image data', () => {
    const types = chunks(encodePng({ width: W, height: H, data: pixels() }, 600)).map((c) => c.type);
    expect(types[0]).toBe('IHDR');
    expect(types[1]).toBe('pHYs');
    expect(types.indexOf('IDAT')).toBeGreaterThan(1);
    expect(types.at(-1)).toBe('IEND');
    expect(types.filter((t) => t === 'pHYs')).toHaveLength(1);
  });

  it('replaces a pHYs chunk already there, keeping the other chunks', () => {
    const plain = encode({ width: W, height: H, data: pixels(), depth: 8, channels: 4, text: { Software: 'Berann' } });
    const twice = withDpi(withDpi(plain, 96), 254);
    const c = chunks(twice);
    expect(c.filter((x) => x.type === 'pHYs')).toHaveLength(1);
    const img = decode(twice, { checkCrc: true });
    expect(img.resolution).toEqual({ x: 10000, y: 10000, unit: 1 });
    expect(img.text).toEqual({ Software: 'Berann' });
    expect(twice.length).toBe(plain.length + 21);
  });

  it('refuses a resolution a PNG cannot state, and bytes that are not a PNG', () => {
    const plain = encode({ width: W, height: H, data: pixels(), depth: 8, channels: 4 });
    for (const dpi of [0, -300, Number.NaN, Infinity, 1e9]) expect(() => withDpi(plain, dpi), String(dpi)).toThrow(/DPI/);
    expect(() => withDpi(new Uint8Array(40), 300)).toThrow(/not a PNG/);
  });
});
