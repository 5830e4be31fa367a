// The `berann` CLI end to end: spawns `node bin/berann.js` on every shared DEM. Builds the bundle first.
import { beforeAll, describe, expect, it } from 'vitest';
import { spawn, spawnSync } from 'node:child_process';
import { createHash } from 'node:crypto';
import { createRequire } from 'node:module';
import { existsSync, mkdtempSync, readFileSync, readdirSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { basename, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import threads from 'node:worker_threads';
import { encode as encodePng } from 'fast-png';

// geotiff.js's web-worker dependency takes a Vitest worker thread without workerData for a web worker; so geotiff is
// imported dynamically, after this.
const wt = threads as { isMainThread: boolean; workerData: unknown };
if (!wt.isMainThread && (wt.workerData === undefined || wt.workerData === null)) wt.workerData = {};

const repo = fileURLToPath(new URL('../..', import.meta.url));
const data = join(repo, '..', 'shared', 'data');
const bin = join(repo, 'bin', 'berann.js');
const sample = (f: string) => join(data, 'samples', f);
const testFile = (f: string) => join(data, 'test', f);
const FUJI = sample('fuji_srtm1_cog.tif');
const FRONTRANGE = sample('frontrange_srtmgl3.tif');
const EVEREST = testFile('everest_srtm3_lzw.tif');

/** Every DEM in shared/data/samples and shared/data/test (the .prj is a side file, not a DEM). */
const allDems = ['samples', 'test'].flatMap((d) =>
  readdirSync(join(data, d)).filter((f) => !f.endsWith('.prj')).sort().map((f) => join(data, d, f)),
);

const gltfValidator = createRequire(import.meta.url)('gltf-validator') as {
  validateBytes(b: Uint8Array, o?: object): Promise<{ issues: { numErrors: number; messages: { code: string; message: string; severity: number }[] } }>;
};

interface RunResult { code: number | null; stdout: string; stderr: string }

function berann(args: string[], env: Record<string, string> = {}): Promise<RunResult> {
  return new Promise((resolve, reject) => {
    const p = spawn(process.execPath, [bin, ...args], { cwd: repo, env: { ...process.env, BERANN_DEBUG: '', BERANN_REPORT_RSS: '', ...env } });
    let stdout = '', stderr = '';
    p.stdout.setEncoding('utf8').on('data', (d: string) => (stdout += d));
    p.stderr.setEncoding('utf8').on('data', (d: string) => (stderr += d));
    p.on('error', reject);
    p.on('close', (code) => resolve({ code, stdout, stderr }));
  });
}

/** Runs f over the items, two at a time (the machine has two cores). */
async function inPairs<T, R>(items: readonly T[], f: (t: T) => Promise<R>): Promise<R[]> {
  const out: R[] = new Array(items.length);
  let next = 0;
  const lane = async () => { while (next < items.length) { const k = next++; out[k] = await f(items[k]); } };
  await Promise.all([lane(), lane()]);
  return out;
}

const sha256 = (file: string) => createHash('sha256').update(readFileSync(file)).digest('hex');

interface InfoJson {
  name: string; width: number; height: number; dtype: string; crs: string | null; geographic: boolean;
  validCells: number; nodataCells: number; min: number; max: number; cells: number; levels: number;
  extent: { west: number; south: number; east: number; north: number }; notices: string[];
}

const infos = new Map<string, InfoJson>();
async function info(file: string): Promise<InfoJson> {
  const cached = infos.get(file);
  if (cached) return cached;
  const r = await berann(['info', file, '--json']);
  expect(r.stderr).toBe('');
  expect(r.code).toBe(0);
  const lines = r.stdout.trim().split('\n');
  expect(lines).toHaveLength(1);
  const j = JSON.parse(lines[0]) as InfoJson;
  infos.set(file, j);
  return j;
}

/** A project with one handle of each kind, placed from the DEM's own extent and elevation range. */
function projectFor(file: string, i: InfoJson): Record<string, any> {
  const { west, south, east, north } = i.extent;
  const at = (fx: number, fy: number): [number, number] => [west + fx * (east - west), south + fy * (north - south)];
  const mid = (i.min + i.max) / 2;
  const rise = Math.max(50, 0.2 * (i.max - i.min));
  const span = (east - west) * (i.geographic ? 111_000 * Math.cos(((south + north) / 2) * (Math.PI / 180)) : 1);
  const [px, py] = at(0.5, 0.5), [vx, vy] = at(0.3, 0.7), [rx, ry] = at(0.7, 0.3);
  return {
    format: 'berann-project',
    version: 1,
    name: `test ${basename(file)}`,
    dem: { name: basename(file), sha256: sha256(file), source: 'file' },
    deformation: { method: 'idw', exponent: 2, alpha: 1, influenceRadius: null },
    handles: [
      { id: 'peak', kind: 'point', from: [px, py, mid], to: [px + 0.02 * (east - west), py, mid + rise] },
      { id: 'lift', kind: 'vertical', from: [vx, vy, mid], to: [vx, vy, mid - rise / 2] },
      { id: 'open', kind: 'radial', from: [rx, ry, mid], to: [rx, ry, mid], radius: Math.abs(span) * 0.15, strength: 0.5 },
    ],
  };
}

let dir: string;
function writeProject(name: string, p: unknown): string {
  const f = join(dir, name);
  writeFileSync(f, typeof p === 'string' ? p : JSON.stringify(p));
  return f;
}
async function projectFile(dem: string): Promise<string> {
  return writeProject(`${basename(dem)}.json`, projectFor(dem, await info(dem)));
}

/** The JSON chunk of a GLB. */
function glbJson(b: Uint8Array): any {
  const v = new DataView(b.buffer, b.byteOffset, b.byteLength);
  expect(v.getUint32(0, true)).toBe(0x46546c67);
  const len = v.getUint32(12, true);
  return JSON.parse(new TextDecoder().decode(b.subarray(20, 20 + len)));
}

function vertexCount(gltf: any): number {
  let n = 0;
  for (const m of gltf.meshes) for (const p of m.primitives) n += gltf.accessors[p.attributes.POSITION].count;
  return n;
}

async function validGlb(file: string): Promise<any> {
  const bytes = new Uint8Array(readFileSync(file));
  const report = await gltfValidator.validateBytes(bytes, { maxIssues: 20 });
  const errors = report.issues.messages.filter((m) => m.severity === 0);
  expect(errors, JSON.stringify(errors)).toEqual([]);
  expect(report.issues.numErrors).toBe(0);
  return glbJson(bytes);
}

/** Nothing named like the output, finished or temporary, is left in the output folder. */
function expectNoOutput(out: string): void {
  expect(existsSync(out)).toBe(false);
  expect(readdirSync(join(out, '..')).filter((f) => f.startsWith(basename(out)))).toEqual([]);
}

/** A failure: the exit code, exactly one line on stderr, starting "berann: ", nothing on stdout. */
function expectOneLineFailure(r: RunResult, code: number, pattern: RegExp): void {
  expect(r.code).toBe(code);
  expect(r.stdout).toBe('');
  const lines = r.stderr.split('\n').filter((l) => l !== '');
  expect(lines, r.stderr).toHaveLength(1);
  expect(lines[0]).toMatch(/^berann: /);
  expect(lines[0]).toMatch(pattern);
  expect(r.stderr).not.toMatch(/\n\s+at /);
}

async function readTiff(file: string) {
  const { fromArrayBuffer } = await import('geotiff');
  const b = readFileSync(file);
  const tiff = await fromArrayBuffer(b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength));
  const image = await tiff.getImage();
  const rasters = (await image.readRasters()) as unknown as Float32Array[];
  return { image, rasters };
}

beforeAll(() => {
  const r = spawnSync(process.execPath, [join(repo, 'scripts', 'build-cli.mjs')], { cwd: repo, encoding: 'utf8' });
  if (r.status !== 0) throw new Error(`CLI build failed: ${r.stderr}`);
  dir = mkdtempSync(join(tmpdir(), 'berann-cli-'));
}, 120_000);

describe('berann --help, --version, usage', () => {
  it('prints help and version on stdout with exit 0', async () => {
    const version = JSON.parse(readFileSync(join(repo, 'package.json'), 'utf8')).version;
    const [h, v, ih, eh] = await Promise.all([berann(['--help']), berann(['--version']), berann(['info', '--help']), berann(['export', '--help'])]);
    expect(h.code).toBe(0);
    expect(h.stdout).toMatch(/berann info <dem>/);
    expect(h.stdout).toMatch(/berann export <dem> --project/);
    expect(v).toEqual({ code: 0, stdout: `berann ${version}\n`, stderr: '' });
    expect(ih.code).toBe(0);
    expect(ih.stdout).toMatch(/--json/);
    expect(eh.code).toBe(0);
    for (const opt of ['--project', '--out', '--format', '--level', '--texture', '--fill-voids', '--tile-vertices', '--threads', '--no-bending', '--quiet']) expect(eh.stdout).toContain(opt);
  });

  it('usage errors exit 2 with one line', async () => {
    const out = join(dir, 'usage.glb');
    const cases: [string[], RegExp][] = [
      [['frobnicate'], /unknown command "frobnicate"/],
      [['info'], /info: expected one DEM file, got 0/],
      [['info', FRONTRANGE, '--bogus'], /info: unknown option --bogus/],
      [['export', FRONTRANGE, '--out', out], /--project <file.json> is required/],
      [['export', FRONTRANGE, '--project', 'x.json'], /--out <file> is required/],
      [['export', FRONTRANGE, '--project', 'x.json', '--out', out, '--format', 'obj'], /--format must be glb, displacement or dem/],
      [['export', FRONTRANGE, '--project', 'x.json', '--out', out, '--level', '-1'], /--level must be a whole number/],
      [['export', FRONTRANGE, '--project', 'x.json', '--out', out, '--tile-vertices', '70000'], /--tile-vertices must be a whole number from 4 to 65535/],
      [['export', FRONTRANGE, '--project', 'x.json', '--out', out, '--wat'], /export: unknown option --wat/],
      [['export', FRONTRANGE, '--project', 'x.json', '--out', out, '--no-bending=yes'], /export: --no-bending takes no value/],
      [['export', FRONTRANGE, '--project', 'x.json', '--out', join(dir, 'u.tif'), '--texture', 'a.png'], /--texture and --tile-vertices apply to --format glb only/],
    ];
    const results = await inPairs(cases, ([args]) => berann(args));
    results.forEach((r, k) => expectOneLineFailure(r, 2, cases[k][1]));
    expectNoOutput(out);
    expect((await berann([])).code).toBe(2);
  });
});

describe('berann info', () => {
  // Sizes are exact and ranges rough, from shared/data/README.md and the summits the files contain.
  const known: Record<string, { w: number; h: number; crs: string | null; min: [number, number]; max: [number, number]; voids?: [number, number] }> = {
    'fuji_srtm1_cog.tif': { w: 1712, h: 1425, crs: 'EPSG:4326', min: [-13, -11], max: [3758, 3760], voids: [1, 200_000] },
    'frontrange_srtmgl3.tif': { w: 758, h: 758, crs: 'EPSG:4326', min: [1546, 1548], max: [4319, 4321], voids: [0, 0] },
    'everest_srtm3_lzw.tif': { w: 1201, h: 1201, crs: 'EPSG:4326', min: [0, 1000], max: [8000, 8849], voids: [0.07 * 1201 * 1201, 0.11 * 1201 * 1201] },
    'rainier_srtm3_deflate.tif': { w: 1201, h: 1201, crs: 'EPSG:4326', min: [0, 600], max: [4000, 4393], voids: [1, 100_000] },
    'N46W122.hgt': { w: 1201, h: 1201, crs: 'EPSG:4326', min: [0, 600], max: [4000, 4393], voids: [1, 100_000] },
    'frontrange_srtmgl3.asc': { w: 758, h: 758, crs: 'EPSG:4326', min: [1546, 1548], max: [4319, 4321] },
    'landlab_pre_runout_DEM.asc': { w: 80, h: 122, crs: null, min: [0, 1000], max: [0, 1000], voids: [1, 9760] },
    'srtm3_N00E010_utm32n.tif': { w: 1205, h: 1197, crs: 'EPSG:32632', min: [-50, 200], max: [500, 1600], voids: [112, 112] },
    'eudem_subset_N2000000E4000000_epsg3035.tif': { w: 42, h: 42, crs: 'EPSG:3035', min: [-100, 100], max: [1000, 4810], voids: [1, 1763] },
    'etopo1_ice_1deg.tif': { w: 361, h: 181, crs: 'EPSG:4326', min: [-11000, -8000], max: [4000, 8849], voids: [0, 0] },
    'fuji_srtm1_terrarium_10_906_404.png': { w: 512, h: 512, crs: 'EPSG:3857', min: [-50, 500], max: [3500, 3777] },
    'fuji_srtm1_terrainrgb_10_906_404.png': { w: 512, h: 512, crs: 'EPSG:3857', min: [-50, 500], max: [3500, 3777] },
    'frontrange_srtmgl3_terrarium_11_423_773.png': { w: 256, h: 256, crs: 'EPSG:3857', min: [1500, 3000], max: [3500, 4350] },
    'frontrange_srtmgl3_terrainrgb_11_423_773.png': { w: 256, h: 256, crs: 'EPSG:3857', min: [1500, 3000], max: [3500, 4350] },
  };

  it('knows every shared DEM', () => {
    expect(allDems.map((f) => basename(f)).sort()).toEqual(Object.keys(known).sort());
  });

  it('--json describes every shared DEM with the known values', async () => {
    const all = await inPairs(allDems, info);
    for (const j of all) {
      const k = known[j.name];
      expect(j.width, j.name).toBe(k.w);
      expect(j.height, j.name).toBe(k.h);
      expect(j.crs, j.name).toBe(k.crs);
      expect(typeof j.dtype).toBe('string');
      expect(j.validCells + j.nodataCells).toBe(k.w * k.h);
      expect(j.min, j.name).toBeGreaterThanOrEqual(k.min[0]);
      expect(j.min, j.name).toBeLessThanOrEqual(k.min[1]);
      expect(j.max, j.name).toBeGreaterThanOrEqual(k.max[0]);
      expect(j.max, j.name).toBeLessThanOrEqual(k.max[1]);
      if (k.voids) {
        expect(j.nodataCells, j.name).toBeGreaterThanOrEqual(k.voids[0]);
        expect(j.nodataCells, j.name).toBeLessThanOrEqual(k.voids[1]);
      }
      expect(j.extent.east).toBeGreaterThan(j.extent.west);
      expect(j.extent.north).toBeGreaterThan(j.extent.south);
      expect(Array.isArray(j.notices)).toBe(true);
      // Each level halves (rounding down) until a side would drop below 2 cells.
      expect(j.levels, j.name).toBe(1 + Math.floor(Math.log2(Math.min(k.w, k.h) / 2)));
    }
    const by = new Map(all.map((j) => [j.name, j]));
    // The same data in two containers reads the same.
    for (const [a, b] of [['N46W122.hgt', 'rainier_srtm3_deflate.tif'], ['frontrange_srtmgl3.asc', 'frontrange_srtmgl3.tif']]) {
      const x = by.get(a)!, y = by.get(b)!;
      expect([x.min, x.max, x.validCells]).toEqual([y.min, y.max, y.validCells]);
      for (const side of ['west', 'south', 'east', 'north'] as const) expect(x.extent[side]).toBeCloseTo(y.extent[side], 6);
    }
    // Fuji's extent is around the summit at 138.73° E, 35.36° N.
    const fuji = by.get('fuji_srtm1_cog.tif')!;
    expect(fuji.extent.west).toBeLessThan(138.73);
    expect(fuji.extent.east).toBeGreaterThan(138.73);
    expect(fuji.extent.south).toBeLessThan(35.36);
    expect(fuji.extent.north).toBeGreaterThan(35.36);
  }, 180_000);

  it('prints a readable summary without --json', async () => {
    const r = await berann(['info', EVEREST]);
    expect(r.code).toBe(0);
    expect(r.stderr).toBe('');
    expect(r.stdout).toMatch(/1,201 × 1,201 cells/);
    expect(r.stdout).toMatch(/EPSG:4326/);
    expect(r.stdout).toMatch(/voids\s+130,\d{3} cells \(9\.\d+%\)/);
  });

  it('--tile and --encoding place and decode a tile PNG whose name says nothing', async () => {
    const original = testFile('fuji_srtm1_terrarium_10_906_404.png');
    const renamed = join(dir, 'tile.png');
    writeFileSync(renamed, readFileSync(original));
    const bare = await berann(['info', renamed, '--json']);
    expectOneLineFailure(bare, 1, /^berann: tile\.png/);
    const [withOpts, wrongTile, badTile] = await Promise.all([
      berann(['info', renamed, '--json', '--tile', '10/906/404', '--encoding', 'terrarium']),
      berann(['info', renamed, '--json', '--tile', '10/900/404', '--encoding', 'terrarium']),
      berann(['info', renamed, '--tile', '10/2000/404']),
    ]);
    expect(withOpts.code, withOpts.stderr).toBe(0);
    const a = JSON.parse(withOpts.stdout), b = await info(original);
    expect([a.extent, a.min, a.max]).toEqual([b.extent, b.min, b.max]);
    expect(JSON.parse(wrongTile.stdout).extent.west).toBeLessThan(b.extent.west);
    expectOneLineFailure(badTile, 2, /--tile 10\/2000\/404 is not a tile address/);
  });

  it('reports the peak memory when BERANN_REPORT_RSS=1', async () => {
    const r = await berann(['info', FRONTRANGE, '--json'], { BERANN_REPORT_RSS: '1' });
    expect(r.code).toBe(0);
    JSON.parse(r.stdout);
    const m = /^maxRSS (\d+)$/m.exec(r.stderr);
    expect(m).not.toBeNull();
    expect(Number(m![1])).toBeGreaterThan(10_000);
  });
});

describe('berann export', () => {
  // Big DEMs at a coarser level to keep the run short; Fuji at full resolution below.
  const levelFor = (j: InfoJson) => (j.cells > 1_000_000 ? 1 : 0);

  it('writes a valid GLB for every shared DEM', async () => {
    for (const dem of allDems) {
      const j = await info(dem);
      const out = join(dir, `${basename(dem)}.glb`);
      const level = levelFor(j);
      const r = await berann(['export', dem, '--project', await projectFile(dem), '--out', out, '--level', String(level)]);
      expect(r.stderr, dem).not.toMatch(/^berann: (?!warning)/m);
      expect(r.code, `${dem}: ${r.stderr}`).toBe(0);
      const gltf = await validGlb(out);
      const full = Math.floor(j.width / 2 ** level) * Math.floor(j.height / 2 ** level);
      expect(vertexCount(gltf), dem).toBeLessThanOrEqual(full);
      expect(vertexCount(gltf), dem).toBeGreaterThan(0.5 * full * (j.validCells / j.cells));
      expect(readdirSync(dir).filter((f) => f.includes('.tmp-'))).toEqual([]);
    }
  }, 300_000);

  it('Fuji at full resolution: progress on stderr, a GLB with one vertex per valid cell', async () => {
    const j = await info(FUJI);
    const out = join(dir, 'fuji-full.glb');
    const r = await berann(['export', FUJI, '--project', await projectFile(FUJI), '--out', out]);
    expect(r.code, r.stderr).toBe(0);
    expect(r.stdout).toBe('');
    expect(r.stderr).toMatch(/reading fuji_srtm1_cog\.tif…/);
    // Fuji's voids are all a collar along its edges: none is filled, all stay holes (one vertex per valid cell).
    expect(r.stderr).toMatch(/deforming 2,439,600 points × 3 handles, 80,331 voids at the edge left empty…/);
    expect(r.stderr).toMatch(/writing fuji-full\.glb \(glb\)…/);
    expect(r.stderr).not.toMatch(/warning/);
    const gltf = await validGlb(out);
    expect(vertexCount(gltf)).toBeLessThanOrEqual(j.width * j.height);
    expect(vertexCount(gltf)).toBeGreaterThanOrEqual(j.validCells * 0.99);
    expect(gltf.asset.extras).toMatchObject({ project: `test ${basename(FUJI)}`, dem: basename(FUJI), demSha256: sha256(FUJI), level: 0, handles: 3 });
  }, 60_000);

  it('gives byte for byte what the pipeline gives in-process (as the app\'s export worker calls it, with node:zlib)', async () => {
    const { readDem } = await import('../../src/core/readers');
    // The CLI compresses GeoTIFFs with node:zlib, the app with fflate: same values, other bytes (docs/geotiff-exports.md).
    const { nodeDeflate } = await import('../../src/node/codecs');
    const { deformForProject, exportBytes, projectExtras } = await import('../../src/core/pipeline');
    const { parseProject } = await import('../../src/core/project');
    const version = JSON.parse(readFileSync(join(repo, 'package.json'), 'utf8')).version;
    const projectPath = await projectFile(EVEREST);
    const project = parseProject(readFileSync(projectPath, 'utf8'));
    const dem = await readDem(new Uint8Array(readFileSync(EVEREST)), { name: basename(EVEREST) });
    const r = await deformForProject(dem, project, { level: 2, fillVoids: 'all' });
    const input = { dem: r.dem, displacement: r.displacement, modelSpace: r.modelSpace };
    for (const format of ['glb', 'dem'] as const) {
      const out = join(dir, `same.${format}`);
      const cli = await berann(['export', EVEREST, '--project', projectPath, '--out', out, '--format', format, '--level', '2', '--fill-voids', '--quiet']);
      expect(cli.code, cli.stderr).toBe(0);
      const extras = format === 'glb' ? { extras: projectExtras(project, { level: 2, generator: `berann ${version}` }) } : {};
      expect(readFileSync(out).equals(Buffer.from(exportBytes(format, { ...input, ...extras }, nodeDeflate)))).toBe(true);
    }
  });

  it('honours the project\'s bending: byte for byte the in-process pipeline, "bending …" on stderr; --no-bending unbends', async () => {
    const { readDem } = await import('../../src/core/readers');
    const { deformForProject, displacementFor, exportBytes, projectExtras } = await import('../../src/core/pipeline');
    const { parseProject } = await import('../../src/core/project');
    const { BENDING_PRESETS, bendingFrame } = await import('../../src/core/bending');
    const { gridPointsFor } = await import('../../src/core/deformation/grid');
    const { nodeDeflate } = await import('../../src/node/codecs');
    const version = JSON.parse(readFileSync(join(repo, 'package.json'), 'utf8')).version;
    const dem = await readDem(new Uint8Array(readFileSync(FRONTRANGE)), { name: basename(FRONTRANGE) });
    const bending = BENDING_PRESETS.berann(bendingFrame(gridPointsFor(dem), { axis: { direction: 30 } }));
    const plainPath = await projectFile(FRONTRANGE);
    const bentPath = writeProject('fr-bent.json', { ...projectFor(FRONTRANGE, await info(FRONTRANGE)), bending });
    const project = parseProject(readFileSync(bentPath, 'utf8'));
    const r = await deformForProject(dem, project, { level: 1 });
    expect(r.bending).not.toBeNull();
    for (const format of ['glb', 'dem', 'displacement'] as const) {
      const out = join(dir, `bent.${format}`);
      const cli = await berann(['export', FRONTRANGE, '--project', bentPath, '--out', out, '--format', format, '--level', '1']);
      expect(cli.code, cli.stderr).toBe(0);
      // The displacement GeoTIFF is the local deformation alone, so nothing is bent for it.
      if (format === 'displacement') expect(cli.stderr).not.toMatch(/bending/);
      else expect(cli.stderr).toMatch(/\nbending 143,641 points…/);
      const extras = format === 'glb' ? { extras: projectExtras(project, { level: 1, generator: `berann ${version}` }) } : {};
      const expected = exportBytes(format, { dem: r.dem, displacement: displacementFor(format, r), modelSpace: r.modelSpace, ...extras }, nodeDeflate);
      expect(readFileSync(out).equals(Buffer.from(expected)), format).toBe(true);
    }
    const gltf = await validGlb(join(dir, 'bent.glb'));
    expect(gltf.asset.extras.bending).toEqual(bending);
    // --no-bending: the bytes of the same project without its bending section.
    const off = join(dir, 'bent-off.glb'), plain = join(dir, 'plain.glb');
    const [a, b] = await Promise.all([
      berann(['export', FRONTRANGE, '--project', bentPath, '--out', off, '--level', '1', '--no-bending']),
      berann(['export', FRONTRANGE, '--project', plainPath, '--out', plain, '--level', '1', '--quiet']),
    ]);
    expect([a.code, b.code], a.stderr + b.stderr).toEqual([0, 0]);
    expect(a.stderr).not.toMatch(/bending/);
    expect(readFileSync(off).equals(readFileSync(plain))).toBe(true);
    expect(readFileSync(off).equals(readFileSync(join(dir, 'bent.glb')))).toBe(false);
    // A bad bending section fails with one line naming the field, before the DEM is read.
    const bad = writeProject('fr-bad-bend.json', { ...projectFor(FRONTRANGE, await info(FRONTRANGE)), bending: { ...bending, curve: [{ distance: 0, angle: 0 }, { distance: 10, angle: 120 }] } });
    expectOneLineFailure(await berann(['export', FRONTRANGE, '--project', bad, '--out', join(dir, 'bad-bend.glb')]), 1, /fr-bad-bend\.json: bending\.curve\[1\]\.angle: must be an angle from −89° to 89°/);
    expectNoOutput(join(dir, 'bad-bend.glb'));
  }, 120_000);

  it('--threads does not change a byte of the output', async () => {
    const project = await projectFile(FRONTRANGE);
    const one = join(dir, 'fr-t1.glb'), two = join(dir, 'fr-t2.glb');
    const [a, b] = await Promise.all([
      berann(['export', FRONTRANGE, '--project', project, '--out', one, '--threads', '1', '--quiet']),
      berann(['export', FRONTRANGE, '--project', project, '--out', two, '--threads', '2', '--quiet']),
    ]);
    expect([a.code, b.code], a.stderr + b.stderr).toEqual([0, 0]);
    expect(readFileSync(one).equals(readFileSync(two))).toBe(true);
  });

  it('--quiet prints nothing; a DEM that is not the project\'s gives a warning, not a failure', async () => {
    const out = join(dir, 'quiet.glb');
    const q = await berann(['export', FRONTRANGE, '--project', await projectFile(FRONTRANGE), '--out', out, '--quiet']);
    expect(q).toEqual({ code: 0, stdout: '', stderr: '' });
    expect(existsSync(out)).toBe(true);
    // The .asc holds the same terrain as the .tif, so the .tif's project fits it, but the bytes differ.
    const w = await berann(['export', testFile('frontrange_srtmgl3.asc'), '--project', await projectFile(FRONTRANGE), '--out', join(dir, 'other.glb'), '--quiet']);
    expect(w.code).toBe(0);
    expect(w.stderr).toMatch(/^berann: warning: frontrange_srtmgl3\.asc does not match the project's DEM \(frontrange_srtmgl3\.tif, sha256 [0-9a-f]{12}…/);
    await validGlb(join(dir, 'other.glb'));
  });

  it('--format displacement and --format dem give GeoTIFFs geotiff.js reads back, on the DEM\'s grid', async () => {
    const j = await info(FRONTRANGE);
    const p = projectFor(FRONTRANGE, j);
    const project = writeProject('fr.json', p);
    const disp = join(dir, 'fr-disp.tif'), dem = join(dir, 'fr-dem.tif'), byExt = join(dir, 'fr-default.tiff');
    const rs = await Promise.all([
      berann(['export', FRONTRANGE, '--project', project, '--out', disp, '--format', 'displacement', '--quiet']),
      berann(['export', FRONTRANGE, '--project', project, '--out', dem, '--format', 'dem', '--quiet']),
    ]);
    for (const r of rs) expect(r, r.stderr).toMatchObject({ code: 0, stderr: '' });
    // A .tiff output without --format is a deformed DEM.
    expect((await berann(['export', FRONTRANGE, '--project', project, '--out', byExt, '--quiet'])).code).toBe(0);
    expect(readFileSync(byExt)).toEqual(readFileSync(dem));

    const d = await readTiff(disp);
    expect([d.image.getWidth(), d.image.getHeight(), d.rasters.length]).toEqual([j.width, j.height, 3]);
    expect(d.image.getOrigin()[0]).toBeCloseTo(j.extent.west, 9);
    expect(d.image.getOrigin()[1]).toBeCloseTo(j.extent.north, 9);
    const px = (X: number, Y: number) => Math.floor((X - j.extent.west) / (j.extent.east - j.extent.west) * j.width) +
      j.width * Math.floor((j.extent.north - Y) / (j.extent.north - j.extent.south) * j.height);
    const peak = p.handles[0], lift = p.handles[1];
    const rise = peak.to[2] - peak.from[2];
    // Beside the raised handle the terrain goes up and east; beside the lowered one it goes down, and only down.
    expect(d.rasters[2][px(peak.from[0], peak.from[1])]).toBeGreaterThan(0.5 * rise);
    expect(d.rasters[0][px(peak.from[0], peak.from[1])]).toBeGreaterThan(0);
    expect(d.rasters[2][px(lift.from[0], lift.from[1])]).toBeLessThan(0);

    const z = await readTiff(dem);
    expect([z.image.getWidth(), z.image.getHeight(), z.rasters.length]).toEqual([j.width, j.height, 1]);
    const orig = await readTiff(FRONTRANGE);
    // Mean change in an 11×11 window around a handle (terrain also shifts sideways, so single cells vary).
    const change = (X: number, Y: number) => {
      const k0 = px(X, Y);
      let s = 0;
      for (let dr = -5; dr <= 5; dr++) for (let dc = -5; dc <= 5; dc++) s += z.rasters[0][k0 + dr * j.width + dc] - orig.rasters[0][k0 + dr * j.width + dc];
      return s / 121;
    };
    expect(change(peak.from[0], peak.from[1])).toBeGreaterThan(0.3 * rise);
    expect(change(lift.from[0], lift.from[1])).toBeLessThan(0);
  });

  it('--level 1 halves the grid', async () => {
    const j = await info(FRONTRANGE);
    const project = await projectFile(FRONTRANGE);
    const out = join(dir, 'fr-l1.glb');
    const r = await berann(['export', FRONTRANGE, '--project', project, '--out', out, '--level', '1']);
    expect(r.code, r.stderr).toBe(0);
    expect(r.stderr).toMatch(/deforming 143,641 points × 3 handles \(level 1\)…/);
    expect(vertexCount(await validGlb(out))).toBe(Math.floor(j.width / 2) * Math.floor(j.height / 2));
    const bad = await berann(['export', FRONTRANGE, '--project', project, '--out', join(dir, 'fr-l30.glb'), '--level', '30', '--quiet']);
    expectOneLineFailure(bad, 1, /level 30/);
    expectNoOutput(join(dir, 'fr-l30.glb'));
  });

  it('--fill-voids on Everest gives a mesh without holes; without it the voids at the edges stay holes', async () => {
    const j = await info(EVEREST);
    const project = await projectFile(EVEREST);
    const holes = join(dir, 'ev-holes.glb'), filled = join(dir, 'ev-filled.glb');
    const [a, b] = await Promise.all([
      berann(['export', EVEREST, '--project', project, '--out', holes, '--level', '1', '--quiet']),
      berann(['export', EVEREST, '--project', project, '--out', filled, '--level', '1', '--fill-voids']),
    ]);
    expect(a.code, a.stderr).toBe(0);
    expect(b.code, b.stderr).toBe(0);
    expect(b.stderr).toMatch(/voids filled…/);
    const full = Math.floor(j.width / 2) * Math.floor(j.height / 2);
    expect(vertexCount(await validGlb(filled))).toBe(full);
    // Everest's interior voids are filled either way; some 2 % of its cells are voids that reach the tile's edges.
    expect(vertexCount(await validGlb(holes))).toBeLessThan(0.99 * full);
    const c = await berann(['export', EVEREST, '--project', project, '--out', holes, '--level', '1']);
    expect(c.stderr).toMatch(/[0-9,]+ voids filled, [0-9,]+ voids at the edge left empty…/);
  });

  it('--tile-vertices 65535 splits the mesh into 16-bit tiles', async () => {
    const out = join(dir, 'fr-tiles.glb');
    const r = await berann(['export', FRONTRANGE, '--project', await projectFile(FRONTRANGE), '--out', out, '--tile-vertices', '65535', '--quiet']);
    expect(r.code, r.stderr).toBe(0);
    const gltf = await validGlb(out);
    const prims = gltf.meshes.flatMap((m: any) => m.primitives);
    expect(prims.length).toBeGreaterThan(1);
    for (const p of prims) {
      expect(gltf.accessors[p.attributes.POSITION].count).toBeLessThanOrEqual(65535);
      expect(gltf.accessors[p.indices].componentType).toBe(5123);
    }
  });

  it('--texture drapes a PNG; anything else is refused', async () => {
    const png = join(dir, 'tex.png');
    const w = 8, h = 4;
    const px = new Uint8Array(w * h * 3).map((_, i) => (i * 37) & 255);
    writeFileSync(png, encodePng({ width: w, height: h, data: px, channels: 3, depth: 8 }));
    const out = join(dir, 'tex.glb');
    const r = await berann(['export', FRONTRANGE, '--project', await projectFile(FRONTRANGE), '--out', out, '--texture', png, '--quiet']);
    expect(r.code, r.stderr).toBe(0);
    const gltf = await validGlb(out);
    expect(gltf.images).toHaveLength(1);
    expect(gltf.images[0].mimeType).toBe('image/png');
    expect(gltf.materials[0].pbrMetallicRoughness.baseColorTexture).toBeDefined();

    const notImage = writeProject('not-an-image.png', 'hello');
    const bad = await berann(['export', FRONTRANGE, '--project', await projectFile(FRONTRANGE), '--out', join(dir, 'tex-bad.glb'), '--texture', notImage]);
    expectOneLineFailure(bad, 1, /not-an-image\.png: not a PNG or JPEG image/);
    expectNoOutput(join(dir, 'tex-bad.glb'));
  });

  it('bad input fails with one line and leaves no output file', async () => {
    const out = join(dir, 'bad.glb');
    const good = await projectFile(FRONTRANGE);
    const corruptDem = writeProject('corrupt.tif', Buffer.concat([Buffer.from([0x49, 0x49, 42, 0, 8, 0, 0, 0]), Buffer.alloc(64, 0xab)]));
    const v2 = writeProject('v2.json', { ...projectFor(FRONTRANGE, await info(FRONTRANGE)), version: 2 });
    const badField = projectFor(FRONTRANGE, await info(FRONTRANGE));
    badField.handles[1].to[1] = 'north';
    const cases: [string[], RegExp][] = [
      [[join(dir, 'missing.tif'), '--project', good], /missing\.tif: no such file$/],
      [[corruptDem, '--project', good], /^berann: corrupt\.tif/],
      [[FRONTRANGE, '--project', join(dir, 'missing.json')], /missing\.json: no such file$/],
      [[FRONTRANGE, '--project', writeProject('garbage.json', '{"format": "berann-project", ')], /garbage\.json: not valid JSON/],
      [[FRONTRANGE, '--project', writeProject('notproject.json', '{"type":"FeatureCollection"}')], /notproject\.json: not a Berann project/],
      [[FRONTRANGE, '--project', v2], /v2\.json: This project was written by a newer Berann \(format version 2\); this version reads version 1\.$/],
      [[FRONTRANGE, '--project', writeProject('badfield.json', badField)], /badfield\.json: handles\[1\]\.to\[1\]: expected a number, got a string$/],
      [[FRONTRANGE, '--project', good, '--texture', join(dir, 'missing.png')], /missing\.png: no such file$/],
    ];
    for (const [args, pattern] of cases) {
      for (const quiet of [[], ['--quiet']]) {
        const r = await berann(['export', ...args, '--out', out, ...quiet]);
        if (quiet.length) expectOneLineFailure(r, 1, pattern);
        else {
          // Progress lines may precede it, but the failure is one line, the last.
          expect(r.code).toBe(1);
          const lines = r.stderr.trim().split('\n');
          expect(lines.filter((l) => l.startsWith('berann: '))).toHaveLength(1);
          expect(lines[lines.length - 1]).toMatch(pattern);
        }
        expectNoOutput(out);
      }
    }
    // An output into a folder that does not exist.
    const r = await berann(['export', FRONTRANGE, '--project', good, '--out', join(dir, 'nowhere', 'x.glb'), '--quiet']);
    expectOneLineFailure(r, 1, /does not exist/);
  }, 60_000);

  it('info on a corrupt DEM fails with one line; BERANN_DEBUG=1 adds the stack', async () => {
    const corrupt = writeProject('corrupt.hgt', Buffer.alloc(1000, 7));
    expectOneLineFailure(await berann(['info', corrupt]), 1, /^berann: corrupt\.hgt/);
    const d = await berann(['info', corrupt], { BERANN_DEBUG: '1' });
    expect(d.code).toBe(1);
    expect(d.stderr).toMatch(/\n\s+at /);
  });

  it('an interrupted export leaves no file behind', async () => {
    const out = join(dir, 'interrupted.glb');
    const project = await projectFile(FUJI);
    const p = spawn(process.execPath, [bin, 'export', FUJI, '--project', project, '--out', out], { cwd: repo });
    let stderr = '';
    p.stderr.setEncoding('utf8').on('data', (d: string) => {
      stderr += d;
      if (/reading/.test(stderr)) p.kill('SIGINT');
    });
    const code = await new Promise<number | null>((resolve) => p.on('close', (c, sig) => resolve(c ?? (sig ? 128 + 2 : null))));
    expect(code).toBe(130);
    expectNoOutput(out);
  });
});
