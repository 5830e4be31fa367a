/**
 * A tiled float32 GeoTIFF written as it is produced, for exports too big to hold whole (the CLI's streamed
 * `--format displacement` and `--format dem`, src/cli/stream-export.ts). Memory is one tile at a time, whatever the
 * raster's size.
 *
 * Layout: little-endian TIFF, PlanarConfiguration = 2 (one plane per band) as the strip writer, square tiles of
 * `tileSize` (a multiple of 16, as TIFF requires), each Deflate-compressed with the floating-point predictor (TIFF
 * predictor 3). Tiles go to the sink in the order they are given; the IFD, whose offsets are only known then, goes
 * after the last tile and the header's first-IFD offset is patched to point at it (GDAL, libtiff and geotiff.js read
 * an IFD anywhere). BigTIFF when the file could pass 4 GiB: decided up front from a bound on the compressed size,
 * since the header's format cannot change once tiles are written. NaN cells are written as `nodata`, which is
 * declared in GDAL_NODATA only if a NaN cell was written, as the strip writer does.
 */
import { DemError, type Georef } from '../dem';
import { fflateDeflate, type Deflate } from './compressor';
import { EXPORT_NODATA } from './nodata';
import {
  entryBytes, entryCount, formatNodata, gdalMetadata, georefEntries, predictFloatRows, TiffType, type TiffEntry, writeEntryValues,
} from './tiff-tags';

export interface TiledGeoTiffOptions {
  width: number;
  height: number;
  /** Number of float32 bands. */
  bands: number;
  georef: Georef;
  /** Band descriptions (GDAL_METADATA role="description"), one per band. */
  description?: string[];
  /** Unit of the band values (GDAL_METADATA role="unittype"). */
  unit?: string;
  /** Dataset-level GDAL_METADATA items. */
  metadata?: Record<string, string>;
  /** Tile side in cells, a multiple of 16; default 512. */
  tileSize?: number;
  /** 'deflate' (with the floating-point predictor) or 'none'; default 'deflate'. */
  compression?: 'none' | 'deflate';
  /** Deflate level 1…9; default 1, as the strip writer. */
  level?: number;
  /** The zlib compressor (node:zlib in the CLI); default fflate. */
  deflate?: Deflate;
  /** true: BigTIFF; false: classic TIFF (refused when it could pass 4 GiB); 'auto' (default): BigTIFF only then. */
  bigTiff?: boolean | 'auto';
  /** The value NaN cells are written as, declared as nodata when there are any; default EXPORT_NODATA (−FLT_MAX). */
  nodata?: number;
}

/** Where the file's bytes go: appended in order, and one patch of the header at the end. */
export interface TiffSink {
  write(bytes: Uint8Array): void;
  patch(position: number, bytes: Uint8Array): void;
}

/** The most a classic TIFF can address. */
const CLASSIC_LIMIT = 0xffffffff;
/** Room for the IFD's own tags (metadata, georeferencing) beyond the tile offsets and counts, in the size bound. */
const IFD_SLACK = 1 << 20;

const LITTLE_ENDIAN = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;

/** Whether a raster of these dimensions and tiles needs BigTIFF: its largest possible file passes 4 GiB. */
export function needsBigTiff(width: number, height: number, bands: number, tileSize: number): boolean {
  return sizeBound(width, height, bands, tileSize, 4) > CLASSIC_LIMIT;
}

/** An upper bound on the file size: zlib never grows data by more than ~0.1 % plus a few bytes a block (RFC 1950/1951
 *  stored blocks), here bounded generously by 1/1024 + 64 bytes a tile, plus the alignment byte. */
function sizeBound(width: number, height: number, bands: number, tileSize: number, offsetBytes: number): number {
  const tiles = Math.ceil(width / tileSize) * Math.ceil(height / tileSize) * bands;
  const raw = tileSize * tileSize * 4;
  return 16 + tiles * (raw + Math.ceil(raw / 1024) + 66) + tiles * 2 * offsetBytes + IFD_SLACK;
}

export class TiledGeoTiffWriter {
  readonly tileSize: number;
  readonly tilesAcross: number;
  readonly tilesDown: number;
  readonly bigTiff: boolean;
  private readonly deflate: Deflate | null;
  private readonly level: number;
  private readonly fill: number;
  private readonly offsets: number[];
  private readonly counts: number[];
  private position = 0;
  private sawNaN = false;
  private finished = false;
  private readonly scratch: Float32Array;
  private readonly shuffled: Uint8Array;

  constructor(private readonly opts: TiledGeoTiffOptions, private readonly sink: TiffSink) {
    const { width, height, bands } = opts;
    if (!Number.isInteger(width) || !Number.isInteger(height) || width < 1 || height < 1 || width > 0xffffffff || height > 0xffffffff) {
      throw new DemError(`Cannot write a GeoTIFF of ${width}×${height} cells.`);
    }
    if (!Number.isInteger(bands) || bands < 1) throw new DemError('Cannot write a GeoTIFF without bands.');
    const ts = opts.tileSize ?? 512;
    if (!Number.isInteger(ts) || ts < 16 || ts % 16 !== 0 || ts > 65520) {
      throw new DemError(`GeoTIFF tiles must be a multiple of 16 cells wide, not ${ts}.`);
    }
    this.tileSize = ts;
    this.tilesAcross = Math.ceil(width / ts);
    this.tilesDown = Math.ceil(height / ts);
    const auto = needsBigTiff(width, height, bands, ts);
    if (opts.bigTiff === false && auto) {
      throw new DemError(`The GeoTIFF of ${width}×${height} cells could pass 4 GiB, more than a classic TIFF can hold.`);
    }
    this.bigTiff = opts.bigTiff === true || (opts.bigTiff !== false && auto);
    this.deflate = (opts.compression ?? 'deflate') === 'deflate' ? (opts.deflate ?? fflateDeflate) : null;
    if (this.deflate && !LITTLE_ENDIAN) throw new Error('Deflate GeoTIFF export needs a little-endian host.');
    this.level = opts.level ?? 1;
    this.fill = Math.fround(opts.nodata ?? EXPORT_NODATA);
    const n = this.tilesAcross * this.tilesDown * bands;
    this.offsets = new Array<number>(n).fill(-1);
    this.counts = new Array<number>(n).fill(0);
    this.scratch = new Float32Array(ts * ts);
    this.shuffled = new Uint8Array(ts * ts * 4);
    // The header; its first-IFD offset is patched in finish().
    const head = new Uint8Array(this.bigTiff ? 16 : 8);
    const view = new DataView(head.buffer);
    head[0] = 0x49; head[1] = 0x49; // "II": little-endian
    if (this.bigTiff) {
      view.setUint16(2, 43, true);
      view.setUint16(4, 8, true); // bytes per offset
      view.setUint16(6, 0, true);
    } else view.setUint16(2, 42, true);
    this.emit(head);
  }

  /** Whether a NaN cell has been written so far (and so nodata will be declared). */
  get hasNoData(): boolean { return this.sawNaN; }

  /** Bytes written so far. */
  get bytesWritten(): number { return this.position; }

  /**
   * Writes tile (tileRow, tileCol) of `band` from `src`: full-width image rows starting at image row `srcRow0`, which
   * must cover the tile's rows. Cells beyond the raster's edge (a partial tile) are padded with 0.
   */
  writeTile(band: number, tileRow: number, tileCol: number, src: Float32Array, srcRow0: number): void {
    const { index, bytes } = this.tileBytes(band, tileRow, tileCol, src, srcRow0, false);
    this.putTile(index, this.deflate ? this.deflate(bytes, this.level) : bytes);
  }

  /**
   * writeTile in two halves, for compressing tiles elsewhere (node:zlib's threadpool) and in parallel: the tile's
   * bytes as they are to be compressed (predicted; a fresh array), and `putTile` with the zlib stream of them (or, for
   * compression 'none', the bytes themselves). Tiles may be put in any order; the file holds them in the order put.
   */
  prepareTile(band: number, tileRow: number, tileCol: number, src: Float32Array, srcRow0: number): { index: number; bytes: Uint8Array } {
    return this.tileBytes(band, tileRow, tileCol, src, srcRow0, true);
  }

  /** Whether tiles are compressed (prepareTile's bytes must then be a zlib stream when put). */
  get compresses(): boolean { return this.deflate !== null; }

  /** Deflate level for prepareTile's bytes. */
  get deflateLevel(): number { return this.level; }

  putTile(index: number, data: Uint8Array): void {
    if (this.finished) throw new Error('TiledGeoTiffWriter: already finished');
    if (this.offsets[index] >= 0) throw new Error(`TiledGeoTiffWriter: tile ${index} written twice`);
    // Word-aligned tiles, as libtiff writes them.
    if (this.position % 2 === 1) this.emit(new Uint8Array(1));
    this.offsets[index] = this.position;
    this.counts[index] = data.length;
    this.emit(data);
  }

  private tileBytes(band: number, tileRow: number, tileCol: number, src: Float32Array, srcRow0: number, fresh: boolean): { index: number; bytes: Uint8Array } {
    if (this.finished) throw new Error('TiledGeoTiffWriter: already finished');
    const { width, height } = this.opts;
    const ts = this.tileSize;
    const index = (band * this.tilesDown + tileRow) * this.tilesAcross + tileCol;
    if (!(band >= 0 && band < this.opts.bands && tileRow >= 0 && tileRow < this.tilesDown && tileCol >= 0 && tileCol < this.tilesAcross)) {
      throw new Error(`TiledGeoTiffWriter: no tile ${band}/${tileRow}/${tileCol}`);
    }
    if (this.offsets[index] >= 0) throw new Error(`TiledGeoTiffWriter: tile ${band}/${tileRow}/${tileCol} written twice`);
    const r0 = tileRow * ts, c0 = tileCol * ts;
    const rows = Math.min(ts, height - r0), cols = Math.min(ts, width - c0);
    if (r0 < srcRow0 || (r0 + rows - srcRow0) * width > src.length) throw new Error('TiledGeoTiffWriter: the rows given do not cover the tile');
    const t = this.scratch;
    if (rows < ts || cols < ts) t.fill(0);
    const fill = this.fill;
    for (let r = 0; r < rows; r++) {
      const s = (r0 + r - srcRow0) * width + c0, d = r * ts;
      for (let c = 0; c < cols; c++) {
        const v = src[s + c];
        if (v !== v) { t[d + c] = fill; this.sawNaN = true; } else t[d + c] = v;
      }
    }
    const bytes = new Uint8Array(t.buffer);
    if (this.deflate) {
      const out = fresh ? new Uint8Array(bytes.length) : this.shuffled;
      predictFloatRows(bytes, out, ts, ts);
      return { index, bytes: out };
    }
    if (LITTLE_ENDIAN) return { index, bytes: fresh ? bytes.slice() : bytes };
    const data = new Uint8Array(bytes.length);
    const v = new DataView(data.buffer);
    for (let i = 0; i < t.length; i++) v.setFloat32(4 * i, t[i], true);
    return { index, bytes: data };
  }

  /** Writes the IFD after the last tile and points the header at it. Every tile must have been written. */
  finish(): void {
    if (this.finished) return;
    const missing = this.offsets.indexOf(-1);
    if (missing >= 0) throw new Error(`TiledGeoTiffWriter: tile ${missing} was never written`);
    const { width, height, bands: spp } = this.opts;
    const big = this.bigTiff;
    const offType = big ? TiffType.LONG8 : TiffType.LONG;
    const entries: TiffEntry[] = [
      { tag: 256, type: TiffType.LONG, values: [width] },
      { tag: 257, type: TiffType.LONG, values: [height] },
      { tag: 258, type: TiffType.SHORT, values: repeat(32, spp) },
      { tag: 259, type: TiffType.SHORT, values: [this.deflate ? 8 : 1] },
      { tag: 262, type: TiffType.SHORT, values: [1] }, // BlackIsZero
      { tag: 277, type: TiffType.SHORT, values: [spp] },
      { tag: 284, type: TiffType.SHORT, values: [2] }, // PlanarConfiguration: separate
      { tag: 305, type: TiffType.ASCII, values: 'Berann' },
      { tag: 322, type: TiffType.LONG, values: [this.tileSize] },
      { tag: 323, type: TiffType.LONG, values: [this.tileSize] },
      { tag: 324, type: offType, values: this.offsets },
      { tag: 325, type: offType, values: this.counts },
    ];
    if (this.deflate) entries.push({ tag: 317, type: TiffType.SHORT, values: [3] }); // floating-point predictor
    if (spp > 1) entries.push({ tag: 338, type: TiffType.SHORT, values: repeat(0, spp - 1) });
    entries.push({ tag: 339, type: TiffType.SHORT, values: repeat(3, spp) }); // IEEE float
    entries.push(...georefEntries(this.opts.georef));
    const meta = gdalMetadata(this.opts.description, this.opts.unit, spp, this.opts.metadata);
    if (meta !== null) entries.push({ tag: 42112, type: TiffType.ASCII, values: meta });
    if (this.sawNaN) entries.push({ tag: 42113, type: TiffType.ASCII, values: formatNodata(this.fill) });
    entries.sort((a, b) => a.tag - b.tag);

    const inline = big ? 8 : 4, entrySize = big ? 20 : 12, countSize = big ? 8 : 2;
    const ifdAt = align(this.position, 8);
    const ifdSize = countSize + entries.length * entrySize + (big ? 8 : 4);
    let extra = ifdAt + ifdSize;
    const valueAt = entries.map((e) => {
      if (entryBytes(e) <= inline) return -1;
      extra = align(extra, 8);
      const at = extra;
      extra += entryBytes(e);
      return at;
    });
    if (!big && extra > CLASSIC_LIMIT) {
      throw new DemError(`The GeoTIFF would be ${(extra / 2 ** 30).toFixed(1)} GiB, more than a classic TIFF can hold.`);
    }
    const out = new Uint8Array(extra - this.position);
    const view = new DataView(out.buffer);
    const base = this.position;
    let p = ifdAt - base;
    if (big) { view.setBigUint64(p, BigInt(entries.length), true); p += 8; } else { view.setUint16(p, entries.length, true); p += 2; }
    entries.forEach((e, k) => {
      view.setUint16(p, e.tag, true);
      view.setUint16(p + 2, e.type, true);
      if (big) view.setBigUint64(p + 4, BigInt(entryCount(e)), true); else view.setUint32(p + 4, entryCount(e), true);
      const vp = p + (big ? 12 : 8);
      if (valueAt[k] < 0) writeEntryValues(view, vp, e);
      else {
        if (big) view.setBigUint64(vp, BigInt(valueAt[k]), true); else view.setUint32(vp, valueAt[k], true);
        writeEntryValues(view, valueAt[k] - base, e);
      }
      p += entrySize;
    });
    // The next-IFD offset stays 0: one image.
    this.emit(out);
    const head = new Uint8Array(big ? 8 : 4);
    const hv = new DataView(head.buffer);
    if (big) hv.setBigUint64(0, BigInt(ifdAt), true); else hv.setUint32(0, ifdAt, true);
    this.sink.patch(big ? 8 : 4, head);
    this.finished = true;
  }

  private emit(bytes: Uint8Array): void {
    this.sink.write(bytes);
    this.position += bytes.length;
  }
}

/** An in-memory sink: the whole file as one array (tests, and small exports). */
export class MemorySink implements TiffSink {
  private chunks: Uint8Array[] = [];
  private length = 0;
  private patches: Array<[number, Uint8Array]> = [];
  write(bytes: Uint8Array): void { this.chunks.push(bytes.slice()); this.length += bytes.length; }
  patch(position: number, bytes: Uint8Array): void { this.patches.push([position, bytes.slice()]); }
  bytes(): Uint8Array {
    const out = new Uint8Array(this.length);
    let at = 0;
    for (const c of this.chunks) { out.set(c, at); at += c.length; }
    for (const [p, b] of this.patches) out.set(b, p);
    return out;
  }
}

function repeat(v: number, n: number): number[] {
  return new Array<number>(n).fill(v);
}

function align(x: number, a: number): number {
  return Math.ceil(x / a) * a;
}
