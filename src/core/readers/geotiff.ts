/**
 * GeoTIFF and Cloud-Optimized GeoTIFF through geotiff.js. Only the first band is read, as elevations.
 * A raster beyond maxCells is read from the largest overview that fits, else as a nearest-neighbour decimation
 * read block row by block row, so that the full grid is never held in memory.
 */
import { fromArrayBuffer, fromCustomClient, type GeoTIFFImage } from 'geotiff';
import { type Dem, DemError, type GeoTransform, MAX_CELLS } from '../dem';
import {
  asDemError, checkDimensions, decimatedSize, decimationNotice, fmtCount, nearestIndices, type Progress, reportProgress, requireValid,
} from './common';
import { crsFromGeoKeys, extentFitsDegrees, type GeoKeys, rawTransform, toCornerTransform, verticalScale } from './geokeys';
import { looksLikeHtml } from './html';
import { BoundedClient, checkRemoteAddress } from './remote';
import { countTiffImages } from './tiff-structure';
import { readFirstBand } from './geotiff-band';

export interface GeoTiffReadOptions {
  name: string;
  maxCells?: number;
  onProgress?: (fraction: number) => void;
}

/** Compressions geotiff.js decodes (TIFF Compression tag values). */
const DECODABLE = new Map<number, string>([
  [1, 'none'], [5, 'LZW'], [6, 'old JPEG'], [7, 'JPEG'], [8, 'Deflate'], [32946, 'Deflate'], [32773, 'PackBits'],
  [34887, 'LERC'], [50000, 'Zstandard'], [50001, 'WebP'],
]);
const KNOWN_UNDECODABLE = new Map<number, string>([
  [2, 'CCITT RLE'], [3, 'CCITT Group 3'], [4, 'CCITT Group 4'], [34712, 'JPEG 2000'], [34925, 'LZMA'],
  [34926, 'Zstandard (old code)'], [34927, 'WebP (old code)'],
]);
/** Most cells one read may decode, padding of partial blocks and interleaved bands included: 2³⁰ (about 32,768²),
 *  64 times MAX_CELLS, for a DEM without overviews read thinned. */
export const MAX_DECODED_CELLS = 2 ** 30;
/** Bytes a compressed block may have beyond twice its raw cells (codec headers on tiny blocks). */
const MAX_BLOCK_OVERHEAD = 64 * 1024;
/** Largest decoded block (tile or strip) accepted: 512 MiB. */
const MAX_BLOCK_BYTES = 512 * 1024 * 1024;
const IMAGE_PHOTOMETRICS = new Map<number, string>([[2, 'RGB colours'], [3, 'palette colours'], [5, 'CMYK colours'], [6, 'YCbCr colours'], [8, 'CIE Lab colours']]);

/** Reads a GeoTIFF held in memory. */
export async function readGeoTiffBytes(bytes: Uint8Array, opts: GeoTiffReadOptions): Promise<Dem> {
  const { name } = opts;
  const count = countTiffImages(name, bytes);
  reportProgress(opts.onProgress, 0.02);
  const ab = bytes.byteOffset === 0 && bytes.byteLength === bytes.buffer.byteLength && bytes.buffer instanceof ArrayBuffer
    ? bytes.buffer
    : (bytes.slice().buffer as ArrayBuffer);
  try {
    const tiff = await fromArrayBuffer(ab);
    const images: GeoTIFFImage[] = [];
    for (let i = 0; i < count; i++) images.push(await tiff.getImage(i));
    return await readFromImages(images, opts, bytes.length);
  } catch (e) {
    throw asDemError(name, e);
  }
}

/** Reads a (Cloud-Optimized) GeoTIFF over HTTP(S) with range requests: only the chosen image's blocks are fetched,
 *  never more than MAX_REMOTE_BYTES in all (remote.ts). */
export async function readGeoTiffFromUrl(url: string, opts: GeoTiffReadOptions & { maxBytes?: number }): Promise<Dem> {
  const { name } = opts;
  const client = new BoundedClient(checkRemoteAddress(url, name), name, opts.maxBytes);
  let tiff;
  try {
    tiff = await fromCustomClient(client);
  } catch (e) {
    if (e instanceof DemError) throw e;
    if (client.firstBytes && looksLikeHtml(client.firstBytes)) throw client.webPage();
    throw new DemError(`${name} could not be opened as a GeoTIFF over the network (${e instanceof Error ? e.message : String(e)}).`);
  }
  try {
    const images: GeoTIFFImage[] = [];
    // Bounded: a corrupt remote IFD chain must not make us loop.
    for (let i = 0; i < 64; i++) {
      try {
        images.push(await tiff.getImage(i));
      } catch (e) {
        if (i === 0 || e instanceof DemError) throw e;
        break;
      }
    }
    return await readFromImages(images, opts, client.fileSize, client);
  } catch (e) {
    throw asDemError(name, e);
  }
}

interface Layout {
  width: number;
  height: number;
  dtype: string;
  bytesPerSample: number;
  compression: number;
  /** A block (tile or strip) as geotiff.js decodes it, in cells. */
  blockWidth: number;
  blockHeight: number;
  /** Samples a decoded block holds per cell: all of them when the samples are interleaved (planar 1). */
  samplesPerBlockCell: number;
  /** Byte counts of the first band's blocks, row by row. */
  byteCounts: ArrayLike<number>;
}

async function readFromImages(
  images: GeoTIFFImage[], opts: GeoTiffReadOptions, fileLength: number | null, remote: BoundedClient | null = null,
): Promise<Dem> {
  const { name } = opts;
  const maxCells = opts.maxCells ?? MAX_CELLS;
  const main = images[0];
  const layout = await checkImage(name, main, fileLength, true);
  const { width: W, height: H } = layout;
  const fd = main.getFileDirectory();
  const notices: string[] = [];

  const keys = (main.getGeoKeys() ?? null) as GeoKeys | null;
  const pixelIsPoint = keys?.GTRasterTypeGeoKey === 2;
  const tags = {
    transformation: (await fd.loadValue('ModelTransformation')) as ArrayLike<number> | undefined,
    tiepoint: (await fd.loadValue('ModelTiepoint')) as ArrayLike<number> | undefined,
    pixelScale: (await fd.loadValue('ModelPixelScale')) as ArrayLike<number> | undefined,
  };
  let raw = rawTransform(name, tags);
  if (raw === null) {
    notices.push(`${name} has no georeferencing; each cell was taken as 1 × 1 metre.`);
    raw = [0, 1, 0, H, 0, -1];
  }
  const transform = toCornerTransform(raw, pixelIsPoint);
  const crs = keys || tags.tiepoint || tags.transformation
    ? crsFromGeoKeys(name, keys, transform, W, H, notices)
    : { epsg: null, geographic: false, unit: 'unknown' as const };
  if (crs.geographic && !extentFitsDegrees(transform, W, H)) {
    throw new DemError(`${name} declares a geographic CRS but its coordinates are not longitudes and latitudes.`);
  }
  const zScale = verticalScale(name, keys, notices);
  const nodata = parseNodata((await fd.loadValue('GDAL_NODATA')) as string | undefined);

  // Choose what to read: the whole image, the largest overview within the limit, or a decimation.
  let image = main;
  let imageLayout = layout;
  let outW = W, outH = H;
  let decimate = false;
  if (W * H > maxCells) {
    const overviews: { image: GeoTIFFImage; w: number; h: number }[] = [];
    for (const im of images.slice(1)) {
      const sub = Number(im.getFileDirectory().getValue('NewSubfileType') ?? 0);
      if ((sub & 4) !== 0 || (sub & 1) === 0) continue; // masks, and pages that are not reduced versions
      const w = im.getWidth(), h = im.getHeight();
      if (w < W && h < H && w >= 1 && h >= 1 && im.getSamplesPerPixel() === main.getSamplesPerPixel()) overviews.push({ image: im, w, h });
    }
    overviews.sort((a, b) => b.w * b.h - a.w * a.h);
    const fit = overviews.find((o) => o.w * o.h <= maxCells);
    const head = `${name} is ${fmtCount(W)} × ${fmtCount(H)} cells, more than the limit of ${fmtCount(maxCells)}`;
    if (fit) {
      image = fit.image;
      outW = fit.w;
      outH = fit.h;
      notices.push(`${head}; read its overview at ${fmtCount(outW)} × ${fmtCount(outH)}.`);
    } else {
      [outW, outH] = decimatedSize(W, H, maxCells);
      // Decimate from the smallest image that still has at least the target resolution.
      const src = overviews.filter((o) => o.w >= outW && o.h >= outH).pop();
      if (src) image = src.image;
      decimate = true;
      notices.push(decimationNotice(name, W, H, maxCells, outW, outH, src !== undefined));
    }
    if (image !== main) imageLayout = await checkImage(name, image, fileLength, false);
  }
  const plan = blockPlan(imageLayout, decimate ? outW : imageLayout.width, decimate ? outH : imageLayout.height);
  checkWork(name, imageLayout, plan, outW, outH, remote);
  reportProgress(opts.onProgress, 0.05);

  const ndCmp = nodata === null ? null : layout.dtype === 'float32' || layout.dtype === 'float16' ? Math.fround(nodata) : nodata;
  const elevations = decimate
    ? await readDecimated(image, imageLayout, plan, outW, outH, ndCmp, zScale, opts.onProgress)
    : await readFirstBand(image, imageLayout, ndCmp, zScale);
  reportProgress(opts.onProgress, 1);

  const fx = W / outW, fy = H / outH;
  let t: GeoTransform = outW === W && outH === H
    ? transform
    : [transform[0], transform[1] * fx, transform[2] * fy, transform[3], transform[4] * fx, transform[5] * fy];
  if (t[2] === 0 && t[4] === 0 && t[5] > 0) {
    // Stored south-up: flip so that row 0 is north, as every consumer of a Dem assumes.
    flipRows(elevations, outW, outH);
    t = [t[0], t[1], 0, t[3] + outH * t[5], 0, -t[5]];
  }
  if (nodata === null) undeclaredNodata(name, elevations, layout.dtype, notices);
  return requireValid({
    name,
    width: outW,
    height: outH,
    elevations,
    georef: { transform: t, ...crs, wkt: null, rasterType: pixelIsPoint ? 'PixelIsPoint' : 'PixelIsArea' },
    nodata,
    dtype: layout.dtype,
    notices,
  });
}

function flipRows(z: Float32Array, w: number, h: number): void {
  const tmp = new Float32Array(w);
  for (let a = 0, b = h - 1; a < b; a++, b--) {
    tmp.set(z.subarray(a * w, a * w + w));
    z.copyWithin(a * w, b * w, b * w + w);
    z.set(tmp, b * w);
  }
}

/** SRTM-like files often omit GDAL_NODATA: int16 −32768 and float values near −FLT_MAX are voids, not terrain. */
function undeclaredNodata(name: string, z: Float32Array, dtype: string, notices: string[]): void {
  let n = 0;
  const float = dtype.startsWith('float');
  if (dtype === 'int16') {
    for (let i = 0; i < z.length; i++) if (z[i] === -32768) { z[i] = NaN; n++; }
  } else if (float) {
    for (let i = 0; i < z.length; i++) if (z[i] < -1e30 || z[i] > 1e30) { z[i] = NaN; n++; }
  }
  if (n > 0) {
    notices.push(`${name} declares no nodata value; its ${n.toLocaleString('en-US')} cells of ${float ? 'about ±3.4e38' : '−32768'} were taken as voids.`);
  }
}

/** GDAL_NODATA is ASCII, NUL-terminated; "nan" and friends mean NaN, which needs no comparison. */
function parseNodata(s: string | undefined): number | null {
  if (typeof s !== 'string') return null;
  const t = s.replace(/\0/g, '').trim();
  if (t === '') return null;
  const v = Number(t);
  if (Number.isNaN(v)) return /^[-+]?nan$/i.test(t) ? NaN : null;
  return v;
}

/** Everything about one image that would make geotiff.js fail, loop or allocate absurdly, checked up front. */
async function checkImage(name: string, image: GeoTIFFImage, fileLength: number | null, isMain: boolean): Promise<Layout> {
  const fd = image.getFileDirectory();
  const width = Number(fd.getValue('ImageWidth'));
  const height = Number(fd.getValue('ImageLength'));
  checkDimensions(name, width, height);
  const compression = Number((await fd.loadValue('Compression')) ?? 1);
  if (!DECODABLE.has(compression)) {
    const known = KNOWN_UNDECODABLE.get(compression);
    throw new DemError(`${name} uses ${known ? `${known} compression` : `compression method ${compression}`}, which Berann cannot decode; re-save it with Deflate or LZW (e.g. gdal_translate -co COMPRESS=DEFLATE).`);
  }
  const spp = Number((await fd.loadValue('SamplesPerPixel')) ?? 1);
  const photometric = Number((await fd.loadValue('PhotometricInterpretation')) ?? 1);
  if (isMain && IMAGE_PHOTOMETRICS.has(photometric)) {
    throw new DemError(`${name} looks like an image (${IMAGE_PHOTOMETRICS.get(photometric)}), not elevations; Berann needs a single-band elevation GeoTIFF.`);
  }
  if (!Number.isInteger(spp) || spp < 1 || spp > 1024) throw new DemError(`${name} is corrupt: it declares ${spp} samples per pixel.`);
  const bpsTag = await fd.loadValue('BitsPerSample');
  const bps = Number(bpsTag === undefined ? 1 : typeof bpsTag === 'number' ? bpsTag : (bpsTag as ArrayLike<number>)[0]);
  const fmtTag = await fd.loadValue('SampleFormat');
  const fmt = Number(fmtTag === undefined ? 1 : typeof fmtTag === 'number' ? fmtTag : (fmtTag as ArrayLike<number>)[0]);
  const kind = fmt === 1 ? 'uint' : fmt === 2 ? 'int' : fmt === 3 ? 'float' : null;
  const okBits = fmt === 3 ? [16, 32, 64] : [8, 16, 32];
  if (kind === null || !okBits.includes(bps)) {
    const what = fmt === 5 || fmt === 6 ? 'complex numbers' : kind === null ? `sample format ${fmt}` : `${bps}-bit ${kind === 'uint' ? 'unsigned integers' : kind === 'int' ? 'integers' : 'floats'}`;
    throw new DemError(`${name} stores ${what}, which Berann cannot read as elevations (it reads 8/16/32-bit integers and 16/32/64-bit floats).`);
  }
  const planar = Number((await fd.loadValue('PlanarConfiguration')) ?? 1);
  const tiled = fd.hasTag('TileWidth');
  const bw = tiled ? Number(await fd.loadValue('TileWidth')) : width;
  const bh = tiled ? Number(await fd.loadValue('TileLength')) : Number((await fd.loadValue('RowsPerStrip')) ?? height);
  if (!Number.isInteger(bw) || !Number.isInteger(bh) || bw < 1 || bh < 1) {
    throw new DemError(`${name} is corrupt: it declares ${tiled ? `tiles of ${bw} × ${bh}` : `${bh} rows per strip`}.`);
  }
  const bytesPerSample = bps / 8;
  // geotiff.js decodes a whole block at once; a single giant strip could not even be decimated in bounded memory.
  const blockBytes = bw * Math.min(bh, height) * bytesPerSample * (planar === 2 ? 1 : spp);
  if (blockBytes > MAX_BLOCK_BYTES) {
    throw new DemError(
      `${name} stores its data in blocks of ${fmtCount(bw)} × ${fmtCount(Math.min(bh, height))} cells, too large to decode; ` +
        `re-save it tiled (e.g. gdal_translate -co TILED=YES).`,
    );
  }
  if (fileLength !== null && compression === 1 && width * height * bytesPerSample * (planar === 2 ? 1 : spp) > fileLength) {
    throw new DemError(
      `${name} declares ${fmtCount(width)} × ${fmtCount(height)} uncompressed cells (${fmtCount(width * height * bytesPerSample * spp)} bytes) ` +
        `but the file has only ${fmtCount(fileLength)} bytes: it is truncated or its header is corrupt.`,
    );
  }
  const blocks = Math.ceil(width / bw) * Math.ceil(height / Math.min(bh, height)) * (planar === 2 ? spp : 1);
  const offsets = (await fd.loadValue(tiled ? 'TileOffsets' : 'StripOffsets')) as ArrayLike<number> | number | undefined;
  const counts = (await fd.loadValue(tiled ? 'TileByteCounts' : 'StripByteCounts')) as ArrayLike<number> | number | undefined;
  const offs = typeof offsets === 'number' ? [offsets] : offsets;
  const cnts = typeof counts === 'number' ? [counts] : counts;
  if (!offs || !cnts || offs.length < blocks || cnts.length < blocks) {
    throw new DemError(`${name} is corrupt: it lists ${offs?.length ?? 0} data blocks where its size needs ${fmtCount(blocks)}.`);
  }
  checkBlocks(name, offs, cnts, blocks, blockBytes, fileLength);
  const bandBlocks = planar === 2 ? blocks / spp : blocks;
  return {
    width, height, dtype: `${kind}${bps}`, bytesPerSample, compression,
    blockWidth: bw, blockHeight: Math.min(bh, height), samplesPerBlockCell: planar === 2 ? 1 : spp,
    byteCounts: Array.prototype.slice.call(cnts, 0, bandBlocks) as number[],
  };
}

/**
 * The data blocks' byte ranges: inside the file, no larger than their cells can need, and each its own. A "tile
 * bomb" points many blocks at the same few compressed bytes, so that a tiny file makes the decoder inflate them over
 * and over; real files never share bytes between blocks (GDAL's sparse files write empty blocks with no bytes at all).
 */
function checkBlocks(
  name: string, offs: ArrayLike<number>, cnts: ArrayLike<number>, blocks: number, blockBytes: number, fileLength: number | null,
): void {
  // Compressed data is at most slightly larger than the raw cells (a JPEG or LERC header on a tiny block).
  const maxCount = 2 * blockBytes + MAX_BLOCK_OVERHEAD;
  const used: number[] = [];
  for (let i = 0; i < blocks; i++) {
    const o = Number(offs[i]), c = Number(cnts[i]);
    if (!Number.isSafeInteger(o) || !Number.isSafeInteger(c) || o < 0 || c < 0) {
      throw new DemError(`${name} is corrupt: data block ${fmtCount(i + 1)} lies at byte ${o} with ${c} bytes.`);
    }
    if (c === 0) continue;
    if (c > maxCount) {
      throw new DemError(
        `${name} is corrupt: data block ${fmtCount(i + 1)} declares ${fmtCount(c)} bytes, where a block of its size needs at most ${fmtCount(maxCount)}.`,
      );
    }
    if (fileLength !== null && o + c > fileLength) {
      throw new DemError(`${name} is truncated: its data runs to byte ${fmtCount(o + c)} but the file has only ${fmtCount(fileLength)} bytes.`);
    }
    used.push(i);
  }
  used.sort((a, b) => Number(offs[a]) - Number(offs[b]));
  for (let k = 1; k < used.length; k++) {
    const a = used[k - 1], b = used[k];
    if (Number(offs[b]) < Number(offs[a]) + Number(cnts[a])) {
      const [first, second] = a < b ? [a, b] : [b, a];
      throw new DemError(
        `${name} is corrupt or deliberately malformed: its data blocks ${fmtCount(first + 1)} and ${fmtCount(second + 1)} point at the same bytes ` +
          `of the file, which real GeoTIFFs never do (such a file can keep a reader busy for hours); Berann does not read it.`,
      );
    }
  }
}

/** Which blocks a read decodes: every block row and column holding a cell that the output samples. */
interface BlockPlan {
  /** Source row and column of each output row and column. */
  rows: Int32Array;
  cols: Int32Array;
  blockRows: number[];
  blockCols: number[];
}

function blockPlan(layout: Layout, w: number, h: number): BlockPlan {
  const rows = nearestIndices(h, layout.height), cols = nearestIndices(w, layout.width);
  const distinct = (idx: Int32Array, size: number) => {
    const out: number[] = [];
    for (const i of idx) {
      const b = Math.floor(i / size);
      if (out[out.length - 1] !== b) out.push(b);
    }
    return out;
  };
  return { rows, cols, blockRows: distinct(rows, layout.blockHeight), blockCols: distinct(cols, layout.blockWidth) };
}

/**
 * Bounds the work of a read before it starts: the cells decoded (a block is decoded whole, so a big block for a few
 * output cells costs all its cells) and, from a server, the bytes downloaded. Compression lets a small file declare
 * far more cells than it could hold uncompressed; LERC and Zstandard encode a constant block in a few bytes.
 */
function checkWork(name: string, layout: Layout, plan: BlockPlan, outW: number, outH: number, remote: BoundedClient | null): void {
  const cells = plan.blockRows.length * plan.blockCols.length * layout.blockWidth * layout.blockHeight * layout.samplesPerBlockCell;
  if (cells > MAX_DECODED_CELLS) {
    throw new DemError(
      `${name}: reading it at ${fmtCount(outW)} × ${fmtCount(outH)} cells would decode ${fmtCount(cells)} cells, more than Berann's limit of ` +
        `${fmtCount(MAX_DECODED_CELLS)}; add overviews (gdaladdo ${name}) or make a smaller copy (gdal_translate -outsize 25% 25%).`,
    );
  }
  if (remote) {
    const across = Math.ceil(layout.width / layout.blockWidth);
    let bytes = 0;
    for (const r of plan.blockRows) for (const c of plan.blockCols) bytes += Number(layout.byteCounts[r * across + c] ?? 0);
    if (bytes > remote.maxBytes) throw remote.tooMuch();
  }
}

/** Nearest-neighbour decimation, reading one band of block rows at a time, and in it only the block columns the output
 *  samples, in runs of at most a few million cells. */
async function readDecimated(
  image: GeoTIFFImage, layout: Layout, plan: BlockPlan, w: number, h: number, nd: number | null, scale: number, onProgress: Progress,
): Promise<Float32Array> {
  const { width: W, height: H, blockWidth: bw, blockHeight: bh } = layout;
  const { rows, cols } = plan;
  const out = new Float32Array(w * h);
  const CHUNK = 1 << 22;
  const chunkBlocks = Math.max(1, Math.floor(CHUNK / bh / bw));
  // Runs of adjacent block columns that hold sampled columns, each read as one window.
  const runs: Array<[number, number]> = [];
  for (const b of plan.blockCols) {
    const last = runs[runs.length - 1];
    if (last && last[1] === b && b - last[0] < chunkBlocks) last[1] = b + 1;
    else runs.push([b, b + 1]);
  }
  let r = 0;
  while (r < h) {
    const y0 = Math.floor(rows[r] / bh) * bh;
    const y1 = Math.min(H, y0 + bh);
    let rEnd = r;
    while (rEnd < h && rows[rEnd] < y1) rEnd++;
    let c = 0;
    for (const [b0, b1] of runs) {
      const x0 = b0 * bw, x1 = Math.min(W, b1 * bw);
      while (c < w && cols[c] < x0) c++;
      let cEnd = c;
      while (cEnd < w && cols[cEnd] < x1) cEnd++;
      if (cEnd === c) continue;
      const data = (await image.readRasters({ samples: [0], window: [x0, y0, x1, y1] }))[0];
      const sw = x1 - x0;
      for (let rr = r; rr < rEnd; rr++) {
        const sBase = (rows[rr] - y0) * sw - x0;
        const oBase = rr * w;
        for (let cc = c; cc < cEnd; cc++) {
          const v = data[sBase + cols[cc]];
          out[oBase + cc] = v === nd ? NaN : v * scale;
        }
      }
      c = cEnd;
    }
    r = rEnd;
    reportProgress(onProgress, 0.05 + (0.9 * r) / h);
  }
  return out;
}
