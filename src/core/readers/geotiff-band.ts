/**
 * The first band of a whole GeoTIFF image in metres (nodata → NaN), block by block.
 *
 * geotiff.js's readRasters copies each decoded block into the raster one cell at a time through a DataView and a
 * reader function, and then the raster is converted to metres in a second pass: on a 1M-cell DEM about a third of
 * what a CLI export spends reading. Where the decoded blocks can be viewed as a typed array as they are (8/16/32-bit
 * integers, 32/64-bit floats, in the host's byte order, one sample per block cell), this asks geotiff.js for the
 * blocks alone (getTileOrStrip, with the decoder readRasters would use) and converts each row of a block straight
 * into the result. The values are the same as readRasters + toMetres give, cell for cell; any other layout (float16,
 * interleaved bands, a byte order not the host's) goes through readRasters.
 */
import type { GeoTIFFImage, Pool, TypedArray } from 'geotiff';
import { getDecoder } from 'geotiff';

type BlockDecoder = Parameters<GeoTIFFImage['getTileOrStrip']>[3];

/** Typed arrays a decoded block of each sample type can be viewed as without conversion. */
const VIEWS: Record<string, new (b: ArrayBufferLike, offset: number, length: number) => TypedArray> = {
  uint8: Uint8Array, int8: Int8Array, uint16: Uint16Array, int16: Int16Array, uint32: Uint32Array, int32: Int32Array,
  float32: Float32Array, float64: Float64Array,
};

const HOST_LITTLE_ENDIAN = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;

export interface BandLayout {
  width: number;
  height: number;
  /** 'int16', 'float32', … (geotiff.ts's checkImage). */
  dtype: string;
  bytesPerSample: number;
  /** Samples a decoded block holds per cell: 1 unless bands are interleaved (planar configuration 1). */
  samplesPerBlockCell: number;
}

/** Band 0 of `image`, in metres: `nd` (the nodata value as stored, or null) becomes NaN, the rest is multiplied by
 *  `scale` (the vertical unit's metres). */
export async function readFirstBand(image: GeoTIFFImage, layout: BandLayout, nd: number | null, scale: number): Promise<Float32Array> {
  const View = VIEWS[layout.dtype];
  const direct = View !== undefined && layout.samplesPerBlockCell === 1 && (layout.bytesPerSample === 1 || image.littleEndian === HOST_LITTLE_ENDIAN);
  const decoder = direct ? await decoderOf(image) : null;
  if (!decoder) return toMetres((await image.readRasters({ samples: [0] }))[0], nd, scale);

  const W = layout.width, H = layout.height;
  const bw = image.getTileWidth(), bh = image.getTileHeight();
  const out = new Float32Array(W * H);
  const blocks: Promise<void>[] = [];
  for (let by = 0; by * bh < H; by++) {
    for (let bx = 0; bx * bw < W; bx++) {
      // All blocks are asked for at once, as readRasters does, so that they decode in parallel where the decoder runs
      // off this thread (node:zlib in the CLI); each is copied as soon as it is ready.
      blocks.push(image.getTileOrStrip(bx, by, 0, decoder).then(({ data }) => {
        const rows = Math.min(bh, H - by * bh), cols = Math.min(bw, W - bx * bw);
        const src = new View(data, 0, Math.floor(data.byteLength / layout.bytesPerSample));
        // geotiff.js's DataView would throw reading past a block that decoded short; so does this.
        if ((rows - 1) * bw + cols > src.length) throw new RangeError(`Offset is outside the bounds of the DataView (block ${bx}, ${by})`);
        for (let r = 0; r < rows; r++) {
          const s = r * bw;
          convertRow(src, s, s + cols, out, (by * bh + r) * W + bx * bw, nd, scale);
        }
      }));
    }
  }
  await Promise.all(blocks);
  return out;
}

/**
 * The decoder readRasters would use for `image`: readRasters hands its compression and decoder parameters to a
 * pool's bindParameters, here on an empty window, so that no block is read. null if geotiff.js did not.
 */
async function decoderOf(image: GeoTIFFImage): Promise<BlockDecoder | null> {
  let bound: { compression: number; params: unknown } | null = null;
  const probe = {
    bindParameters(compression: number, params: unknown) {
      bound = { compression, params };
      return { decode: () => Promise.reject(new Error('no block is read through the probe')) };
    },
  };
  await image.readRasters({ samples: [0], window: [0, 0, 0, 0], pool: probe as unknown as Pool });
  if (bound === null) return null;
  const { compression, params } = bound as { compression: number; params: unknown };
  return (await getDecoder(compression, params as Parameters<typeof getDecoder>[1])) as unknown as BlockDecoder;
}

/** src[from, to) → out[at…] in metres. The same arithmetic as toMetres, so the same float32 values. */
function convertRow(src: TypedArray, from: number, to: number, out: Float32Array, at: number, nd: number | null, scale: number): void {
  if (nd === null) {
    if (scale === 1) out.set(src.subarray(from, to), at);
    else for (let i = from, o = at; i < to; i++, o++) out[o] = src[i] * scale;
  } else if (scale === 1 && exactInFloat32(src)) {
    // Copied and searched natively: a short export's JavaScript loops run unoptimized for much of their first pass.
    // Every value of these types is a float32 exactly, so comparing after the copy is comparing the sample.
    const row = out.subarray(at, at + (to - from));
    row.set(src.subarray(from, to));
    for (let o = row.indexOf(nd); o !== -1; o = row.indexOf(nd, o + 1)) row[o] = NaN;
  } else if (scale === 1) {
    for (let i = from, o = at; i < to; i++, o++) {
      const v = src[i];
      out[o] = v === nd ? NaN : v;
    }
  } else {
    for (let i = from, o = at; i < to; i++, o++) {
      const v = src[i];
      out[o] = v === nd ? NaN : v * scale;
    }
  }
}

const exactInFloat32 = (a: TypedArray) =>
  a instanceof Float32Array || a instanceof Int16Array || a instanceof Uint16Array || a instanceof Int8Array || a instanceof Uint8Array;

/** Raw samples → metres, nodata → NaN, in one pass. */
export function toMetres(src: TypedArray, nd: number | null, scale: number): Float32Array {
  const n = src.length;
  const out = src instanceof Float32Array && nd === null && scale === 1 ? src : new Float32Array(n);
  if (out === src) return out;
  convertRow(src, 0, n, out, 0, nd, scale);
  return out;
}
