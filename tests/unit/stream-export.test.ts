/**
 * Streaming: an export read, deformed and written by windows of rows equals the whole-grid export bit for bit, on
 * DEMs small enough for both. The whole-grid export is the in-memory pipeline (deformForProject, displacementFor,
 * exportBytes: what `berann export` runs for a DEM within 4096²); the windowed one is streamExport with windows and
 * tiles far smaller than the DEM, so that every window seam, tile edge and the deformed DEM's halo are exercised.
 */
import { describe, it, expect, beforeAll, afterAll } from 'vitest';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { createHash } from 'node:crypto';
import { tmpdir } from 'node:os';
import { basename, join } from 'node:path';
// helpers first: it prepares geotiff.js for Vitest's worker threads.
import { DATA, readGeoTiff } from './export/helpers';
import { readDem } from '../../src/core/readers';
import { parseProject, type Project } from '../../src/core/project';
import { deformForProject, displacementFor, exportBytes } from '../../src/core/pipeline';
import { BENDING_PRESETS, bendingFrame } from '../../src/core/bending';
import { gridPointsFor } from '../../src/core/deformation/grid';
import { checkGlbSize, streamExport, type StreamFormat } from '../../src/cli/stream-export';
import type { Dem } from '../../src/core/dem';
import { borderVoids } from '../../src/core/voids';

const FRONTRANGE = DATA('samples/frontrange_srtmgl3.tif'); // 758², 256² tiles, no voids
const UTM = DATA('test/srtm3_N00E010_utm32n.tif'); // 1205 × 1197, strips, projected, 112 voids
const EVEREST = DATA('test/everest_srtm3_lzw.tif'); // 1201², voids enclosed by data

let dir: string;
beforeAll(() => { dir = mkdtempSync(join(tmpdir(), 'berann-stream-')); });
afterAll(() => rmSync(dir, { recursive: true, force: true }));

const quiet = { stage() {}, fraction() {}, done() {} };
const demCache = new Map<string, Dem>();
async function dem(file: string): Promise<Dem> {
  if (!demCache.has(file)) demCache.set(file, await readDem(readFileSync(file), { name: basename(file) }));
  return demCache.get(file)!;
}

/** A project with a point, a vertical and a radial handle placed from the DEM's extent (as the CLI tests do). */
function projectFor(file: string, d: Dem, deformation: Record<string, unknown>, extra: Record<string, unknown> = {}): Project {
  const t = d.georef.transform;
  const west = t[0], north = t[3], east = t[0] + d.width * t[1], south = t[3] + d.height * t[5];
  const at = (fx: number, fy: number): [number, number] => [west + fx * (east - west), south + fy * (north - south)];
  const [px, py] = at(0.5, 0.5), [vx, vy] = at(0.3, 0.7), [rx, ry] = at(0.7, 0.3), [cx, cy] = at(0.2, 0.2);
  const span = (east - west) * (d.georef.geographic ? 111_000 * Math.cos(((south + north) / 2) * (Math.PI / 180)) : 1);
  return parseProject(JSON.stringify({
    format: 'berann-project', version: 1, name: 'stream',
    dem: { name: basename(file), sha256: createHash('sha256').update(readFileSync(file)).digest('hex'), source: 'file' },
    deformation: { method: 'idw', exponent: 2, alpha: 1, influenceRadius: null, ...deformation },
    handles: [
      // Moved 3 % of the extent south-east and up: tens of rows, more than a window.
      { id: 'peak', kind: 'point', from: [px, py, 3000], to: [px + 0.03 * (east - west), py - 0.04 * (north - south), 3600] },
      { id: 'lift', kind: 'vertical', from: [vx, vy, 3000], to: [vx, vy, 2700] },
      { id: 'open', kind: 'radial', from: [rx, ry, 3000], to: [rx, ry, 3000], radius: Math.abs(span) * 0.15, strength: 0.5 },
      { id: 'pin', kind: 'point', from: [cx, cy, 3000], to: [cx, cy, 3000] },
    ],
    ...extra,
  }), 'stream.json');
}

/** The whole-grid export, as `berann export` makes it in memory. */
async function wholeGrid(file: string, project: Project, format: StreamFormat): Promise<Uint8Array> {
  const deformed = await deformForProject(await dem(file), project, { level: 0, fillVoids: 'interior', bending: true });
  return exportBytes(format, { dem: deformed.dem, displacement: displacementFor(format, deformed), modelSpace: deformed.modelSpace });
}

let n = 0;
async function windowed(file: string, project: Project, format: StreamFormat, windowRows: number, tileSize: number, initialHalo?: number) {
  const tmp = join(dir, `out-${n++}.tif`);
  const warnings: string[] = [];
  const r = await streamExport({
    demPath: file, projectFile: 'stream.json', project, format, fillVoids: 'interior', bending: true, threads: 1, tileSize, windowRows,
    residuals: true, progress: quiet, warn: (w) => warnings.push(w), ...(initialHalo !== undefined ? { initialHalo } : {}),
    target: { open() { writeFileSync(tmp, ''); }, get tmp() { return tmp; } },
  });
  return { bytes: new Uint8Array(readFileSync(tmp)), result: r, warnings };
}

async function bands(bytes: Uint8Array) {
  const img = await (await readGeoTiff(bytes)).getImage();
  const rasters = (await img.readRasters({ interleave: false })) as unknown as Float32Array[];
  return { img, bands: Array.from({ length: img.getSamplesPerPixel() }, (_, b) => rasters[b]) };
}

/** Every value's bits equal (NaN and −FLT_MAX included), band by band, and the georeferencing and metadata. */
async function expectSameRaster(a: Uint8Array, b: Uint8Array): Promise<void> {
  const A = await bands(a), B = await bands(b);
  expect([B.img.getWidth(), B.img.getHeight(), B.bands.length]).toEqual([A.img.getWidth(), A.img.getHeight(), A.bands.length]);
  for (let k = 0; k < A.bands.length; k++) {
    const x = new Uint32Array(A.bands[k].buffer, A.bands[k].byteOffset, A.bands[k].length);
    const y = new Uint32Array(B.bands[k].buffer, B.bands[k].byteOffset, B.bands[k].length);
    let differ = 0;
    for (let i = 0; i < x.length; i++) if (x[i] !== y[i]) differ++;
    expect(differ, `band ${k}: values that differ`).toBe(0);
  }
  expect(B.img.getBoundingBox()).toEqual(A.img.getBoundingBox());
  expect(B.img.getGeoKeys()).toEqual(A.img.getGeoKeys());
  expect(await B.img.getGDALNoData()).toEqual(await A.img.getGDALNoData());
  expect(await B.img.getGDALMetadata()).toEqual(await A.img.getGDALMetadata());
}

describe('streamed export (windows of rows, tiled output) equals the whole-grid export bit for bit', () => {
  const cases: Array<[string, string, Record<string, unknown>]> = [
    ['Front Range, IDW', FRONTRANGE, {}],
    // A general exponent: the kernel normalises distances by the WHOLE grid's size, which each window must use.
    ['Front Range, IDW exponent 3', FRONTRANGE, { exponent: 3 }],
    ['Front Range, MLS', FRONTRANGE, { method: 'mls' }],
    // Projected CRS, strips, 112 voids at the edge (left empty by both).
    ['UTM 32N strips with edge voids, MLS α 1.5', UTM, { method: 'mls', alpha: 1.5 }],
  ];
  for (const [label, file, deformation] of cases) {
    for (const format of ['displacement', 'dem'] as const) {
      it(`${label}: --format ${format}`, async () => {
        const d = await dem(file);
        const project = projectFor(file, d, deformation);
        const whole = await wholeGrid(file, project, format);
        // 32-row windows in 16² tiles (the deformed DEM's windows need not be whole tiles: 23 rows).
        const small = await windowed(file, project, format, format === 'dem' ? 23 : 32, 16);
        await expectSameRaster(whole, small.bytes);
        expect(small.result.voids).toBe(0 + (file === UTM ? 112 : 0));
        // Voids that reach the edge stay empty in memory too: nothing to warn about.
        expect(small.warnings).toEqual([]);
        // The window size changes nothing: one window holding the whole DEM gives the same file, byte for byte.
        const one = await windowed(file, project, format, d.height, 16);
        expect(Buffer.compare(Buffer.from(one.bytes), Buffer.from(small.bytes))).toBe(0);
      }, 60_000);
    }
  }

  it('the deformed DEM of a bent project: the bend\'s frame from a first pass, then the same cells', async () => {
    const d = await dem(FRONTRANGE);
    const bending = BENDING_PRESETS.berann(bendingFrame(gridPointsFor(d), { axis: { direction: 30 } }));
    const project = projectFor(FRONTRANGE, d, {}, { bending });
    const whole = await wholeGrid(FRONTRANGE, project, 'dem');
    const small = await windowed(FRONTRANGE, project, 'dem', 40, 16);
    expect(small.result.bent).toBe(true);
    await expectSameRaster(whole, small.bytes);
  }, 60_000);

  it('the deformed DEM when the terrain moves farther than the halo: started again, wider, with the same cells', async () => {
    const d = await dem(FRONTRANGE);
    const base = projectFor(FRONTRANGE, d, { method: 'mls' });
    // The peak dragged north (up the rows), 4 % of the extent: 30 rows, against the order rows are written in.
    const north = 0.04 * d.height * Math.abs(d.georef.transform[5]);
    const peak = base.handles[0];
    const project = { ...base, handles: [{ ...peak, to: [peak.to[0], peak.from[1] + north, peak.to[2]] }, ...base.handles.slice(1)] } as Project;
    const whole = await wholeGrid(FRONTRANGE, project, 'dem');
    // No halo at all: the first triangle that moves up a row overtakes a row already written.
    const small = await windowed(FRONTRANGE, project, 'dem', 16, 16, 0);
    expect(small.result.restarts).toBeGreaterThan(0);
    await expectSameRaster(whole, small.bytes);
  }, 60_000);

  it('a south-up GeoTIFF: windows read from the bottom of the file, north first, as the whole-file reader flips it', async () => {
    const d = await dem(FRONTRANGE);
    const { writeGeoTiff } = await import('../../src/core/export/geotiff-writer');
    const t = d.georef.transform;
    const flipped = new Float32Array(d.elevations.length);
    for (let r = 0; r < d.height; r++) flipped.set(d.elevations.subarray(r * d.width, (r + 1) * d.width), (d.height - 1 - r) * d.width);
    const southUp = join(dir, 'south-up.tif');
    writeFileSync(southUp, writeGeoTiff({ width: d.width, height: d.height, bands: [flipped],
      georef: { ...d.georef, transform: [t[0], t[1], 0, t[3] + d.height * t[5], 0, -t[5]] } }));
    const su = await dem(southUp);
    expect(su.elevations).toEqual(d.elevations);
    const project = projectFor(southUp, su, {});
    for (const format of ['displacement', 'dem'] as const) {
      const whole = await wholeGrid(southUp, project, format);
      const small = await windowed(southUp, project, format, 48, 16);
      await expectSameRaster(whole, small.bytes);
    }
  }, 60_000);

  it('Prevent folds: the step count searched over the windows as over the whole grid, the same cells', async () => {
    const d = await dem(FRONTRANGE);
    const withRadial = projectFor(FRONTRANGE, d, { preventFolds: true });
    const project = { ...withRadial, handles: withRadial.handles.filter((h) => h.kind !== 'radial') } as Project;
    const whole = await wholeGrid(FRONTRANGE, project, 'displacement');
    const small = await windowed(FRONTRANGE, project, 'displacement', 64, 32);
    await expectSameRaster(whole, small.bytes);
    // With a radial handle, the fold-free composition subtracts each point's model position after adding the radial
    // push, and that position's float64 rounding depends on the window's origin: dx, dy may then differ by one unit
    // in float32's last place (docs/cli.md), never more.
    const wholeRadial = await bands(await wholeGrid(FRONTRANGE, withRadial, 'displacement'));
    const smallRadial = await bands((await windowed(FRONTRANGE, withRadial, 'displacement', 64, 32)).bytes);
    for (let k = 0; k < 3; k++) {
      const a = wholeRadial.bands[k], b = smallRadial.bands[k];
      let worst = 0;
      for (let i = 0; i < a.length; i++) if (a[i] !== b[i]) worst = Math.max(worst, Math.abs(a[i] - b[i]) / Math.abs(a[i]));
      expect(worst, `band ${k}`).toBeLessThanOrEqual(2 ** -23);
    }
  }, 120_000);

  it('Prevent folds where folds remain: the windows check the doubled steps on the same blocks and pick the same K', async () => {
    const d = await dem(FRONTRANGE);
    // Two handles dragged through each other's paths: the search doubles K and checks the folded blocks each time.
    const t = d.georef.transform;
    const x = (f: number) => t[0] + f * d.width * t[1], y = (f: number) => t[3] + f * d.height * t[5];
    const base = projectFor(FRONTRANGE, d, { preventFolds: true });
    const project = { ...base, handles: [
      { ...base.handles[0], id: 'a', from: [x(0.4), y(0.45), 3000], to: [x(0.6), y(0.55), 3000] },
      { ...base.handles[0], id: 'b', from: [x(0.6), y(0.55), 3000], to: [x(0.4), y(0.45), 3000] },
    ] } as Project;
    const deformed = await deformForProject(d, project, { level: 0 });
    expect(deformed.displacement.steps).toBeGreaterThan(1);
    const small = await windowed(FRONTRANGE, project, 'displacement', 48, 16);
    await expectSameRaster(await wholeGrid(FRONTRANGE, project, 'displacement'), small.bytes);
  }, 120_000);

  it('Prevent folds where the steps still fold: the windows apply the same fold repair, and nothing folds', async () => {
    const d = await dem(FRONTRANGE);
    // Six handles on a ring of 25 cells turned by 90°, six counterweights outside (the rotation of fold-fixtures.ts):
    // IDW t = 3 twists the terrain next to each handle more tightly than the mesh can follow.
    const t = d.georef.transform;
    const at = (c: number, r: number): [number, number, number] => [t[0] + c * t[1], t[3] + r * t[5], 3000];
    const base = projectFor(FRONTRANGE, d, { method: 'idw', exponent: 3, preventFolds: true });
    const c0 = d.width / 2, r0 = d.height / 2, R = 25, turn = Math.PI / 2, handles = [];
    for (let i = 0; i < 6; i++) {
      const a = (i * Math.PI) / 3 + 0.2;
      handles.push({ ...base.handles[0], id: `h${i}`, from: at(c0 + R * Math.cos(a), r0 + R * Math.sin(a)), to: at(c0 + R * Math.cos(a + turn), r0 + R * Math.sin(a + turn)) });
      const o = at(c0 + 2.2 * R * Math.cos(a + 0.5), r0 + 2.2 * R * Math.sin(a + 0.5));
      handles.push({ ...base.handles[0], id: `c${i}`, from: o, to: o });
    }
    const project = { ...base, handles } as Project;
    const deformed = await deformForProject(d, project, { level: 0 });
    expect(deformed.displacement.repaired).toBe(true);
    const small = await windowed(FRONTRANGE, project, 'displacement', 48, 16);
    expect(small.result.analysis.folds.foldedCells).toBe(0);
    await expectSameRaster(await wholeGrid(FRONTRANGE, project, 'displacement'), small.bytes);
  }, 120_000);

  it('the report\'s analysis: fold-over and the largest displacement summed over the windows as over the whole grid', async () => {
    const { analyseDeformation } = await import('../../src/cli/report');
    const d = await dem(FRONTRANGE);
    // Two handles dragged past each other: the terrain folds, across window seams.
    const t = d.georef.transform;
    const x = (f: number) => t[0] + f * d.width * t[1], y = (f: number) => t[3] + f * d.height * t[5];
    const base = projectFor(FRONTRANGE, d, {});
    const project = { ...base, handles: [
      { ...base.handles[0], id: 'a', from: [x(0.4), y(0.45), 3000], to: [x(0.6), y(0.55), 3000] },
      { ...base.handles[0], id: 'b', from: [x(0.6), y(0.55), 3000], to: [x(0.4), y(0.45), 3000] },
    ] } as Project;
    const deformed = await deformForProject(d, project, { level: 0 });
    const whole = analyseDeformation(deformed.grid, deformed.displacement, deformed.modelSpace, project.handles, deformed.controlPoints, deformed.params);
    const small = await windowed(FRONTRANGE, project, 'displacement', 48, 16);
    const got = small.result.analysis;
    expect(whole.folds.foldedCells).toBeGreaterThan(100);
    expect(got.folds.foldedCells).toBe(whole.folds.foldedCells);
    expect(got.folds.area).toBe(whole.folds.area);
    expect(got.folds.fraction).toBe(whole.folds.fraction);
    expect(got.largest).toEqual(whole.largest);
    expect(got.residuals).toEqual(whole.residuals);
  }, 60_000);

  it('voids: streaming fills none, and says how many of those the whole-grid export fills it left empty', async () => {
    const d = await dem(EVEREST);
    const border = borderVoids(d.elevations, d.width, d.height);
    let edge = 0;
    for (const b of border) edge += b;
    const interior = 130_953 - edge;
    expect(interior).toBeGreaterThan(1000);
    const project = projectFor(EVEREST, d, {});
    const small = await windowed(EVEREST, project, 'displacement', 512, 256);
    expect(small.result.voids).toBe(130_953);
    expect(small.result.voidRegions).toEqual({ interior, edge });
    expect(small.warnings.join('\n')).toMatch(new RegExp(`${interior.toLocaleString('en-US')} cells without data enclosed by data were left empty: an export streamed by windows .* does not fill voids; fill them first \\(gdal_fillnodata\\.py\\) or export a coarser level \\(--level 1\\)`));
    const back = await bands(small.bytes);
    let nodata = 0;
    for (const v of back.bands[0]) if (v === Math.fround(-3.4028234663852886e38)) nodata++;
    expect(nodata).toBe(130_953);
  }, 60_000);
});

describe('checkGlbSize', () => {
  it('refuses a GLB beyond glTF\'s 4 GiB and names the finest --level that fits and the GeoTIFF outputs', () => {
    expect(() => checkGlbSize('big.tif', 16_528, 17_408, 0)).toThrow(
      /^big\.tif: a GLB of 16,528 × 17,408 points would be about 15\.0 GiB, more than glTF allows \(4 GiB: a GLB's length is a 32-bit number\); export a coarser level \(--level 1: 8,264 × 8,704 points, about 3\.8 GiB\) or a GeoTIFF \(--format dem or --format displacement\)/,
    );
    expect(() => checkGlbSize('big.tif', 16_528, 17_408, 1)).not.toThrow();
    expect(() => checkGlbSize('fuji.tif', 1712, 1425, 0)).not.toThrow();
  });
});
