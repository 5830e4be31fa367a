/** Shared fixtures for the exporter tests: small DEMs, real DEMs read with geotiff.js, and a GLB parser. */
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';
import threads from 'node:worker_threads';
import type { Dem, Georef } from '../../../src/core/dem';
import type { Displacement } from '../../../src/core/deformation/reference';

/** geotiff.js pulls in the web-worker package, which, loaded inside a worker thread without workerData (as Vitest's
 *  'threads' pool runs test files), takes itself for a web worker and throws. Giving it an empty workerData makes it
 *  behave as on the main thread; with the 'forks' pool this is a no-op. Done when this module is evaluated, so a test
 *  file that imports this module before anything that imports geotiff (the project's readers) is covered too. */
const t = threads as { isMainThread: boolean; workerData: unknown };
if (!t.isMainThread && (t.workerData === undefined || t.workerData === null)) t.workerData = {};

async function geotiff(): Promise<typeof import('geotiff')> {
  return import('geotiff');
}

export async function readGeoTiff(bytes: Uint8Array): ReturnType<typeof import('geotiff')['fromArrayBuffer']> {
  const { fromArrayBuffer } = await geotiff();
  return fromArrayBuffer(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer);
}

export const DATA = (rel: string): string => fileURLToPath(new URL(`../../../../shared/data/${rel}`, import.meta.url));

export const UTM30: Georef = {
  transform: [500000, 30, 0, 4100000, 0, -30], epsg: 32632, wkt: null, geographic: false, unit: 'metre', rasterType: 'PixelIsArea',
};

export function syntheticDem(w: number, h: number, f: (col: number, row: number) => number, georef: Georef = UTM30): Dem {
  const elevations = new Float32Array(w * h);
  for (let r = 0; r < h; r++) for (let c = 0; c < w; c++) elevations[r * w + c] = f(c, r);
  return { name: 'synthetic', width: w, height: h, elevations, georef, nodata: null, dtype: 'float32', notices: [] };
}

export function zeroDisplacement(w: number, h: number): Displacement {
  const n = w * h;
  return { width: w, height: h, dx: new Float32Array(n), dy: new Float32Array(n), dz: new Float32Array(n) };
}

/** A GeoTIFF from the shared data as a Dem (first image, optionally a window), nodata → NaN. A small stand-in for
 *  the project's readers so these tests depend only on the exporters. */
export async function readTiffDem(rel: string, window?: [number, number, number, number]): Promise<Dem> {
  const buf = readFileSync(DATA(rel));
  const tiff = await readGeoTiff(buf);
  const img = await tiff.getImage();
  const [ox, oy] = img.getOrigin();
  const [rx, ry] = img.getResolution();
  const [c0, r0, c1, r1] = window ?? [0, 0, img.getWidth(), img.getHeight()];
  const raster = (await img.readRasters({ window: [c0, r0, c1, r1], interleave: false }))[0] as ArrayLike<number>;
  const nodata = img.getGDALNoData();
  const w = c1 - c0, h = r1 - r0;
  const elevations = new Float32Array(w * h);
  for (let i = 0; i < w * h; i++) {
    const v = raster[i];
    elevations[i] = nodata !== null && (v === nodata || Math.fround(v) === Math.fround(nodata)) ? NaN : v;
  }
  const keys = img.getGeoKeys() ?? {};
  const geographic = keys.GTModelTypeGeoKey === 2;
  const epsg = (geographic ? keys.GeographicTypeGeoKey : keys.ProjectedCSTypeGeoKey) ?? null;
  return {
    name: rel, width: w, height: h, elevations, nodata, dtype: 'float32', notices: [],
    georef: {
      transform: [ox + c0 * rx, rx, 0, oy + r0 * ry, 0, ry], epsg, wkt: null, geographic,
      unit: geographic ? 'degree' : 'metre', rasterType: 'PixelIsArea',
    },
  };
}

export interface ParsedGlb {
  json: any; // eslint-disable-line @typescript-eslint/no-explicit-any
  bin: Uint8Array;
}

export function parseGlb(bytes: Uint8Array): ParsedGlb {
  const v = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (v.getUint32(0, true) !== 0x46546c67) throw new Error('not a GLB');
  const jsonLen = v.getUint32(12, true);
  const json = JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + jsonLen)));
  const binLen = v.getUint32(20 + jsonLen, true);
  const bin = bytes.subarray(28 + jsonLen, 28 + jsonLen + binLen);
  return { json, bin };
}

/** The values of accessor k as a typed array (no strides: the exporter writes tightly packed views). */
export function accessor(g: ParsedGlb, k: number): Float32Array | Uint32Array | Uint16Array {
  const a = g.json.accessors[k];
  const bv = g.json.bufferViews[a.bufferView];
  const comps = { SCALAR: 1, VEC2: 2, VEC3: 3 }[a.type as 'SCALAR' | 'VEC2' | 'VEC3'];
  const len = a.count * comps;
  const at = g.bin.byteOffset + bv.byteOffset + (a.byteOffset ?? 0);
  const buf = g.bin.buffer.slice(at, at + len * (a.componentType === 5123 ? 2 : 4));
  if (a.componentType === 5126) return new Float32Array(buf);
  if (a.componentType === 5125) return new Uint32Array(buf);
  return new Uint16Array(buf);
}

export interface ValidationReport {
  issues: { numErrors: number; numWarnings: number; numInfos: number; numHints: number; messages: Array<{ code: string; message: string; severity: number; pointer?: string }> };
}

export async function validate(bytes: Uint8Array): Promise<ValidationReport> {
  // gltf-validator is CommonJS without type declarations.
  const validator = createRequire(import.meta.url)('gltf-validator') as { validateBytes(b: Uint8Array, o: object): Promise<ValidationReport> };
  return validator.validateBytes(new Uint8Array(bytes), { maxIssues: 100 });
}
