// Issue #9, item 5: a UTM DEM with a nodata collar (as after reprojection) must not get invented terrain there.
// Interior voids are filled by default; voids that reach the raster's border stay empty in every output (no GLB
// triangle, nodata in both GeoTIFFs), and 'all' (`--fill-voids`, the project's dem.fillVoids) fills them too.
// Real data: shared/data/test/srtm3_N00E010_utm32n.tif (SRTM3 reprojected to UTM 32N) with a collar wedge and two
// interior holes punched into it here.
import { accessor, parseGlb, readGeoTiff, validate } from './export/helpers';
import { beforeAll, describe, expect, it } from 'vitest';
import { spawn } from 'node:child_process';
import { mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { readDem } from '../../src/core/readers';
import type { Dem } from '../../src/core/dem';
import { pyramidLevel } from '../../src/core/pyramid';
import { modelSpaceFor, modelToCrs } from '../../src/core/model-space';
import { writeGeoTiff } from '../../src/core/export/geotiff-writer';
import { EXPORT_NODATA } from '../../src/core/export/nodata';
import { deformForProject, displacementFor, exportBytes, prepareDeformation, projectExtras, type DeformedProject } from '../../src/core/pipeline';
import { fillVoidsOf, newProject, parseProject, serializeProject, withFillVoids, withHandles, type Project } from '../../src/core/project';
import { decodeProjectLink, encodeProjectLink } from '../../src/core/project/link';
import type { VoidFill } from '../../src/core/voids';

const repo = fileURLToPath(new URL('../..', import.meta.url));
const FILE = join(repo, '..', 'shared', 'data', 'test', 'srtm3_N00E010_utm32n.tif');
const LEVEL = 1;
/** Two interior holes [r0, r1, c0, c1) at full resolution, well inside the data. */
const HOLES: Array<[number, number, number, number]> = [[600, 640, 300, 360], [900, 916, 800, 830]];

let dem: Dem; // the collar DEM, full resolution
let project: Project;

/** The collar: every cell with col/w − row/h > 0.55 (a wedge along the north and east edges) is nodata. */
function withCollar(d: Dem): Dem {
  const z = d.elevations.slice();
  for (let r = 0; r < d.height; r++) for (let c = 0; c < d.width; c++) if (c / d.width - r / d.height > 0.55) z[r * d.width + c] = NaN;
  for (const [r0, r1, c0, c1] of HOLES) for (let r = r0; r < r1; r++) for (let c = c0; c < c1; c++) z[r * d.width + c] = NaN;
  return { ...d, name: 'collar_utm32n.tif', elevations: z, notices: [] };
}

/** Independent of src/core/voids.ts: NaN cells 8-connected to the border, by breadth-first search. */
function collarMask(z: Float32Array, w: number, h: number): Uint8Array {
  const m = new Uint8Array(w * h);
  const queue: number[] = [];
  for (let i = 0; i < w * h; i++) {
    const r = Math.floor(i / w), c = i % w;
    if ((r === 0 || c === 0 || r === h - 1 || c === w - 1) && Number.isNaN(z[i])) { m[i] = 1; queue.push(i); }
  }
  for (let k = 0; k < queue.length; k++) {
    const i = queue[k], r = Math.floor(i / w), c = i % w;
    for (let dr = -1; dr <= 1; dr++) for (let dc = -1; dc <= 1; dc++) {
      const rr = r + dr, cc = c + dc;
      if (rr < 0 || cc < 0 || rr >= h || cc >= w) continue;
      const j = rr * w + cc;
      if (!m[j] && Number.isNaN(z[j])) { m[j] = 1; queue.push(j); }
    }
  }
  return m;
}

const count = (m: Uint8Array) => m.reduce((s, v) => s + v, 0);

/** Cells where `pred` disagrees with the mask (one expect per array: per-cell expects are slow). */
function mismatches(mask: Uint8Array, pred: (i: number) => boolean): number {
  let n = 0;
  for (let i = 0; i < mask.length; i++) if (pred(i) !== (mask[i] === 1)) n++;
  return n;
}

async function readBack(bytes: Uint8Array): Promise<{ nodata: number | null; bands: Float32Array[] }> {
  const img = await (await readGeoTiff(bytes)).getImage();
  const bands = (await img.readRasters({ interleave: false })) as unknown as Float32Array[];
  return { nodata: img.getGDALNoData(), bands: Array.from({ length: img.getSamplesPerPixel() }, (_, b) => bands[b]) };
}

/** Grid (col, row) of every GLB vertex, from its uv (u = (col + ½)/w, v = (row + ½)/h), and the triangles. */
function glbGrid(bytes: Uint8Array, w: number, h: number): { cells: Int32Array; idx: ArrayLike<number> } {
  const g = parseGlb(bytes);
  const p = g.json.meshes[0].primitives[0];
  const uv = accessor(g, p.attributes.TEXCOORD_0) as Float32Array;
  const cells = new Int32Array(uv.length / 2);
  for (let k = 0; k < cells.length; k++) cells[k] = Math.round(uv[2 * k + 1] * h - 0.5) * w + Math.round(uv[2 * k] * w - 0.5);
  return { cells, idx: accessor(g, p.indices) };
}

const exportsOf = (r: DeformedProject, p: Project) => ({
  glb: exportBytes('glb', { dem: r.dem, displacement: displacementFor('glb', r), modelSpace: r.modelSpace, extras: projectExtras(p, { level: LEVEL, generator: 'test' }) }),
  displacement: exportBytes('displacement', { dem: r.dem, displacement: displacementFor('displacement', r), modelSpace: r.modelSpace }),
  dem: exportBytes('dem', { dem: r.dem, displacement: displacementFor('dem', r), modelSpace: r.modelSpace }),
});

beforeAll(async () => {
  const raw = await readDem(new Uint8Array(readFileSync(FILE)), { name: 'srtm3_N00E010_utm32n.tif' });
  expect(raw.georef.epsg).toBe(32632);
  dem = withCollar(raw);
  // One vertical lift at the centre with a 20 km reach: no horizontal displacement anywhere, none near the collar.
  const ms = modelSpaceFor(dem);
  const [X, Y] = modelToCrs(ms, 0, 0);
  const base = newProject({ name: dem.name, sha256: 'e'.repeat(64), source: 'file' }, 'collar');
  project = parseProject({
    ...withHandles(base, [{ id: 'lift', kind: 'point', from: [X, Y, 500], to: [X, Y, 800] }]),
    deformation: { method: 'idw', exponent: 2, alpha: 1, influenceRadius: 20000 },
  });
}, 60_000);

describe('a UTM DEM with a nodata collar', () => {
  it('fills the interior holes and keeps the collar empty by default', () => {
    const raw = pyramidLevel(dem, LEVEL);
    const collar = collarMask(raw.elevations, raw.width, raw.height);
    const voids = raw.elevations.reduce((s, z) => s + (Number.isNaN(z) ? 1 : 0), 0);
    expect(count(collar)).toBeGreaterThan(0.08 * raw.width * raw.height); // the wedge: a tenth of the extent
    expect(voids - count(collar)).toBeGreaterThan(500); // the holes are interior
    const p = prepareDeformation(dem, project, { level: LEVEL });
    expect(p.filledVoids).toBe(voids - count(collar));
    expect(p.emptyVoids).toBe(count(collar));
    expect(mismatches(collar, (i) => Number.isNaN(p.dem.elevations[i]))).toBe(0);
    expect(p.dem.notices.join(' ')).toMatch(/cells without data \([0-9.]+%\) were filled .*reach the DEM's edge and were left empty/);
    // The caller's DEM keeps its voids.
    expect(Number.isNaN(dem.elevations[HOLES[0][0] * dem.width + HOLES[0][2]])).toBe(true);
  });

  it('writes no GLB triangle touching the collar and nodata there in both GeoTIFFs', async () => {
    const r = await deformForProject(dem, project, { level: LEVEL });
    const { width: w, height: h } = r.dem;
    const collar = collarMask(pyramidLevel(dem, LEVEL).elevations, w, h);
    expect(mismatches(collar, (i) => Number.isNaN(r.displacement.dz[i]))).toBe(0);
    const out = exportsOf(r, project);

    const { cells, idx } = glbGrid(out.glb, w, h);
    let touching = 0;
    for (let t = 0; t < idx.length; t++) touching += collar[cells[idx[t]]];
    expect(touching).toBe(0);
    let expected = 0; // triangles with three data corners, split as docs/gltf.md says
    for (let row = 0; row + 1 < h; row++) for (let col = 0; col + 1 < w; col++) {
      const i = row * w + col;
      if (!collar[i] && !collar[i + 1] && !collar[i + w]) expected++;
      if (!collar[i + 1] && !collar[i + w] && !collar[i + w + 1]) expected++;
    }
    expect(idx.length / 3).toBe(expected);
    expect((await validate(out.glb)).issues.numErrors).toBe(0);

    const disp = await readBack(out.displacement);
    const dem2 = await readBack(out.dem);
    expect(disp.nodata).toBe(EXPORT_NODATA);
    expect(dem2.nodata).toBe(EXPORT_NODATA);
    const nodata = Math.fround(EXPORT_NODATA);
    for (const b of disp.bands) expect(mismatches(collar, (i) => b[i] === nodata)).toBe(0);
    expect(mismatches(collar, (i) => dem2.bands[0][i] === nodata)).toBe(0);
    // The filled holes are terrain in the deformed DEM, lifted where the handle reaches.
    const [r0, , c0] = HOLES[0];
    const k = Math.floor(r0 / 2 + 5) * w + Math.floor(c0 / 2 + 5);
    expect(dem2.bands[0][k]).toBeGreaterThan(0);
  }, 60_000);

  it('\'all\' (--fill-voids, dem.fillVoids) fills the collar too: a GLB without holes, GeoTIFFs without nodata', async () => {
    const r = await deformForProject(dem, project, { level: LEVEL, fillVoids: 'all' });
    const { width: w, height: h } = r.dem;
    expect(r.emptyVoids).toBe(0);
    expect(r.dem.elevations.some((z) => Number.isNaN(z))).toBe(false);
    const out = exportsOf(r, project);
    const { cells, idx } = glbGrid(out.glb, w, h);
    expect(cells.length).toBe(w * h);
    expect(idx.length / 3).toBe(2 * (w - 1) * (h - 1));
    expect((await readBack(out.displacement)).nodata).toBeNull();
    expect((await readBack(out.dem)).nodata).toBeNull();
  }, 60_000);

  it('the project records the choice as dem.fillVoids, written only when on, and links carry it', () => {
    expect(fillVoidsOf(project)).toBe('interior');
    const all = withFillVoids(project, 'all');
    const text = serializeProject(all);
    expect(JSON.parse(text).dem).toEqual({ name: dem.name, sha256: 'e'.repeat(64), source: 'file', fillVoids: true });
    expect(fillVoidsOf(parseProject(text))).toBe('all');
    expect(serializeProject(withFillVoids(all, 'interior'))).toBe(serializeProject(project));
    expect(serializeProject(project)).not.toMatch(/fillVoids/);
    expect(() => parseProject({ ...JSON.parse(text), dem: { ...JSON.parse(text).dem, fillVoids: 'yes' } }, 'p.json')).toThrow(/p\.json: dem\.fillVoids/);
    // A shareable link carries it.
    expect(fillVoidsOf(decodeProjectLink(encodeProjectLink(all)))).toBe('all');
    expect(fillVoidsOf(decodeProjectLink(encodeProjectLink(project)))).toBe('interior');
  });
});

describe('berann export on the collar DEM', () => {
  let dir: string;
  let tif: string;
  const run = (args: string[]) => new Promise<{ code: number | null; stderr: string }>((resolve, reject) => {
    const p = spawn(process.execPath, [join(repo, 'bin', 'berann.js'), ...args], { cwd: repo, env: { ...process.env, BERANN_DEBUG: '' } });
    let stderr = '';
    p.stderr.setEncoding('utf8').on('data', (d: string) => (stderr += d));
    p.on('error', reject);
    p.on('close', (code) => resolve({ code, stderr }));
  });
  const projectFile = (name: string, which: VoidFill) => {
    const f = join(dir, name);
    writeFileSync(f, serializeProject(withFillVoids(project, which)));
    return f;
  };

  beforeAll(() => {
    dir = mkdtempSync(join(tmpdir(), 'berann-collar-'));
    tif = join(dir, 'collar_utm32n.tif');
    writeFileSync(tif, writeGeoTiff({ width: dem.width, height: dem.height, bands: [dem.elevations], georef: dem.georef, nodata: EXPORT_NODATA }));
  });

  it('fills interior voids only by default; --fill-voids or the project\'s dem.fillVoids fills all', async () => {
    const interior = projectFile('interior.json', 'interior'), all = projectFile('all.json', 'all');
    const outs = { plain: join(dir, 'plain.tif'), flag: join(dir, 'flag.tif'), fromProject: join(dir, 'project.tif') };
    const a = await run(['export', tif, '--project', interior, '--out', outs.plain, '--format', 'displacement', '--level', String(LEVEL), '--threads', '1']);
    expect(a.code, a.stderr).toBe(0);
    expect(a.stderr).toMatch(/[0-9,]+ voids filled, [0-9,]+ voids at the edge left empty…/);
    const b = await run(['export', tif, '--project', interior, '--out', outs.flag, '--format', 'displacement', '--level', String(LEVEL), '--fill-voids', '--quiet']);
    const c = await run(['export', tif, '--project', all, '--out', outs.fromProject, '--format', 'displacement', '--level', String(LEVEL), '--quiet']);
    expect(b.code, b.stderr).toBe(0);
    expect(c.code, c.stderr).toBe(0);
    const plain = await readBack(new Uint8Array(readFileSync(outs.plain)));
    expect(plain.nodata).toBe(EXPORT_NODATA);
    const raw = pyramidLevel(dem, LEVEL);
    const collar = collarMask(raw.elevations, raw.width, raw.height);
    const nodata = Math.fround(EXPORT_NODATA);
    expect(count(collar)).toBeGreaterThan(0);
    for (const b of plain.bands) expect(mismatches(collar, (i) => b[i] === nodata)).toBe(0);
    expect((await readBack(new Uint8Array(readFileSync(outs.flag)))).nodata).toBeNull();
    expect(readFileSync(outs.fromProject).equals(readFileSync(outs.flag))).toBe(true);
  }, 240_000);
});
