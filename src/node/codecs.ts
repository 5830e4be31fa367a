/**
 * Native (node:zlib) Deflate for the CLI: the GeoTIFF writers' compressor and geotiff.js's decoder for Deflate
 * GeoTIFFs (compression 8 and 32946). fflate and pako, which the core uses so that it runs in a browser too, are pure
 * JavaScript and 2–3× slower (docs/geotiff-exports.md, *Compression in the CLI*). Node only: src/core never imports
 * this; the CLI injects it.
 */
import { deflate, deflateSync, inflate, inflateSync, type ZlibOptions } from 'node:zlib';
import { Inflate } from 'fflate';
import { addDecoder, BaseDecoder } from 'geotiff';
import type { AsyncDeflate, Deflate } from '../core/export/compressor';
import { clampLevel } from '../core/export/compressor';

/** memLevel 9 (zlib's largest hash chains' table): on float elevation data measured ~10 % faster than the default 8
 *  at level 1, and slightly smaller. */
const deflateOptions = (level: number): ZlibOptions => ({ level: clampLevel(level), memLevel: 9 });

/** zlib (RFC 1950) by node:zlib on this thread. */
export const nodeDeflate: Deflate = (data, level) => deflateSync(data, deflateOptions(level));

/** Room for any zlib stream of `n` bytes (zlib's deflateBound for stored blocks, with margin), so that node:zlib
 *  hands the whole stream back in one buffer: with its default 16 KiB chunks, each strip costs this thread dozens of
 *  callbacks and a concatenation. The chunking does not change the stream. */
const wholeStream = (n: number) => n + (n >> 3) + (n >> 6) + 1024;

/** zlib by node:zlib on libuv's threadpool: strips given at once compress in parallel (UV_THREADPOOL_SIZE, 4 by
 *  default). */
export const nodeDeflateAsync: AsyncDeflate = (data, level) =>
  new Promise((resolve, reject) => {
    deflate(data, { ...deflateOptions(level), chunkSize: Math.max(16384, wholeStream(data.length)) }, (err, out) => (err ? reject(err) : resolve(out)));
  });

interface DecoderParameters {
  tileWidth: number;
  tileHeight: number;
  bitsPerSample: number | ArrayLike<number>;
  planarConfiguration: number;
  predictor?: number;
}

/** Bytes a decoded block can hold: a whole tile (or full strip) of its samples. NaN when the parameters are unusable. */
export function blockBytes(p: DecoderParameters): number {
  const bits = typeof p.bitsPerSample === 'number' ? [p.bitsPerSample] : Array.from(p.bitsPerSample ?? []);
  if (bits.length === 0) return NaN;
  const perCell = p.planarConfiguration === 2 ? Math.max(...bits) / 8 : bits.reduce((a, b) => a + b, 0) / 8;
  return Math.ceil(p.tileWidth * p.tileHeight * perCell);
}

/**
 * Inflates a block into at most `limit` bytes, ignoring what a stream holds beyond, as libtiff does (it stops when
 * the block is full): a hostile block cannot make us allocate more than its cells. A corrupt stream (bad header,
 * data or checksum) or one cut short throws, as pako (geotiff.js's own inflate) does; the readers turn that into
 * "<file> is corrupt" or "<file> is truncated".
 */
export function inflateBlock(data: Uint8Array, limit: number): Uint8Array {
  const bounded = Number.isFinite(limit) && limit > 0;
  try {
    // One output chunk as big as the block (see wholeStream): no 16 KiB pieces to concatenate.
    return inflateSync(data, bounded ? { maxOutputLength: limit, chunkSize: Math.max(16384, limit) } : {});
  } catch (e) {
    if (!bounded || (e as { code?: string }).code !== 'ERR_BUFFER_TOO_LARGE') throw e;
    return inflatePrefix(data, limit);
  }
}

/** Async inflateBlock on libuv's threadpool, so that the blocks geotiff.js asks for at once inflate in parallel. */
export function inflateBlockAsync(data: Uint8Array, limit: number): Promise<Uint8Array> {
  const bounded = Number.isFinite(limit) && limit > 0;
  return new Promise((resolve, reject) => {
    // One output chunk as big as the block (see wholeStream): one callback per block, no concatenation.
    inflate(data, bounded ? { maxOutputLength: limit, chunkSize: Math.max(16384, limit) } : {}, (err, out) => {
      if (!err) resolve(out);
      else if (bounded && (err as { code?: string }).code === 'ERR_BUFFER_TOO_LARGE') {
        try { resolve(inflatePrefix(data, limit)); } catch (e) { reject(e); }
      } else reject(err);
    });
  });
}

/** The first `limit` bytes of a stream that inflates to more (rare: a malformed or hostile file), in bounded memory:
 *  fflate fed 64 KiB at a time, stopped as soon as the block is full. */
function inflatePrefix(data: Uint8Array, limit: number): Uint8Array {
  const out = new Uint8Array(limit);
  let have = 0;
  const full = new Error('block full');
  const z = new Inflate((chunk) => {
    const n = Math.min(chunk.length, limit - have);
    out.set(chunk.subarray(0, n), have);
    have += n;
    if (have >= limit) throw full;
  });
  // The 2-byte zlib header and 4-byte Adler-32 around raw Deflate; fflate's Inflate is raw Deflate.
  const raw = data.subarray(2);
  try {
    for (let at = 0; at < raw.length; at += 65536) z.push(raw.subarray(at, at + 65536), at + 65536 >= raw.length);
  } catch (e) {
    if (e !== full) throw e;
  }
  return out.subarray(0, have);
}

/**
 * Undoes TIFF predictor 3 (floating point) in place, exactly as geotiff.js's applyPredictor does, for a block of
 * `width`-cell rows: per row, a byte-wise running sum over `stride` interleaved samples, then the bytes regrouped from
 * most-significant-first planes into little-endian values. geotiff.js copies every row and indexes byte by byte; this
 * reuses one scratch row and, for float32 on a little-endian host, works a 32-bit word at a time: the running sum of
 * one sample per cell four bytes per step (prefixSumBytes), the regrouping one store per value. About 4× faster than
 * geotiff.js on 1M float32 cells.
 */
export function undoFloatPredictor(block: ArrayBufferLike, width: number, height: number, bits: readonly number[], planar: number): ArrayBufferLike {
  const bps = bits[0] / 8;
  if (bits.some((b) => b !== bits[0]) || !Number.isInteger(bps)) throw new Error('When decoding with predictor, all samples must have the same size.');
  const stride = planar === 2 ? 1 : bits.length;
  const rowBytes = stride * width * bps, wc = stride * width;
  const tmp = new Uint8Array(rowBytes);
  const words = bps === 4 && LITTLE_ENDIAN && block.byteLength % 4 === 0 ? new Uint32Array(block) : null;
  for (let i = 0; i < height; i++) {
    // The last strip of an image holds fewer rows than RowsPerStrip.
    if (i * rowBytes >= block.byteLength) break;
    const row = new Uint8Array(block, i * rowBytes, rowBytes);
    if (words && stride === 1) prefixSumBytes(words, (i * rowBytes) >> 2, rowBytes >> 2);
    else for (let k = stride; k < rowBytes; k++) row[k] += row[k - stride];
    tmp.set(row);
    if (words) {
      for (let j = 0, w = (i * rowBytes) >> 2; j < wc; j++, w++) words[w] = (tmp[j] << 24) | (tmp[wc + j] << 16) | (tmp[2 * wc + j] << 8) | tmp[3 * wc + j];
    } else if (bps === 4) {
      for (let j = 0, o = 0; j < wc; j++, o += 4) {
        row[o] = tmp[3 * wc + j]; row[o + 1] = tmp[2 * wc + j]; row[o + 2] = tmp[wc + j]; row[o + 3] = tmp[j];
      }
    } else {
      for (let j = 0; j < wc; j++) for (let b = 0; b < bps; b++) row[bps * j + b] = tmp[(bps - b - 1) * wc + j];
    }
  }
  return block;
}

const LITTLE_ENDIAN = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;

/** Four bytes added lane by lane, mod 256, without carries from one lane into the next. */
const addBytes4 = (a: number, b: number) => (((a & 0x7f7f7f7f) + (b & 0x7f7f7f7f)) ^ ((a ^ b) & 0x80808080)) >>> 0;

/** The byte-wise running sum (mod 256) of words [from, from + n), bytes in little-endian order: within each word by two
 *  shifted adds, then the previous word's last byte added to all four lanes. */
function prefixSumBytes(w: Uint32Array, from: number, n: number): void {
  let carry = 0;
  for (let i = from; i < from + n; i++) {
    let x = w[i];
    x = addBytes4(x, x << 8);
    x = addBytes4(x, x << 16);
    x = addBytes4(x, Math.imul(carry, 0x01010101));
    w[i] = x;
    carry = x >>> 24;
  }
}

/** Whether blocks inflate on the calling thread rather than on libuv's threadpool (inflateBlocksHere). */
let inflateHere = false;

/**
 * Makes the Deflate decoder inflate each block on the calling thread (true) or on the threadpool (false, the
 * default). The CLI's in-memory export reads its DEM while V8 compiles the kernel (and, with --threads, its
 * deformation workers start) on the other cores: blocks queued on the threadpool then wait for a core (on two cores, tens of
 * milliseconds), where inflating them here, a millisecond or so each, does not. A streamed export, which reads
 * while nothing else starts, keeps the threadpool's parallel inflating.
 */
export function inflateBlocksHere(on: boolean): void {
  inflateHere = on;
}

/** geotiff.js's Deflate decoder with node:zlib in place of pako, and a faster floating-point predictor; predictor 2
 *  stays geotiff.js's (BaseDecoder). */
class NodeDeflateDecoder extends BaseDecoder {
  override async decode(buffer: ArrayBufferLike): Promise<ArrayBufferLike> {
    const p = this.parameters as DecoderParameters;
    if (p.predictor !== 3) return super.decode(buffer);
    const bits = typeof p.bitsPerSample === 'number' ? [p.bitsPerSample] : Array.from(p.bitsPerSample);
    return undoFloatPredictor(await this.decodeBlock(buffer), p.tileWidth, p.tileHeight, bits, p.planarConfiguration);
  }

  override async decodeBlock(buffer: ArrayBufferLike): Promise<ArrayBufferLike> {
    const data = new Uint8Array(buffer), limit = blockBytes(this.parameters as DecoderParameters);
    const out = inflateHere ? inflateBlock(data, limit) : await inflateBlockAsync(data, limit);
    // geotiff.js views the result as whole ArrayBuffer; a Buffer may share a larger one.
    return out.byteOffset === 0 && out.byteLength === out.buffer.byteLength
      ? out.buffer
      : out.buffer.slice(out.byteOffset, out.byteOffset + out.byteLength);
  }
}

let registered = false;

/** Makes every geotiff.js read in this process inflate Deflate blocks with node:zlib; LZW, JPEG, LERC, Zstandard and
 *  the rest keep geotiff.js's decoders. Idempotent. */
export function registerNodeDecoders(): void {
  if (registered) return;
  registered = true;
  // preferWorker false: geotiff.js's worker pool is not used in Node (the readers pass none).
  addDecoder([8, 32946], () => Promise.resolve(NodeDeflateDecoder as unknown as typeof BaseDecoder), undefined, false);
}
