// The project's bending through the export pipeline on a real DEM (Front Range, SRTMGL3, 758², exported at level 1).
import { accessor, parseGlb, readGeoTiff, validate, type ParsedGlb } from './export/helpers';
import { beforeAll, describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { readDem } from '../../src/core/readers';
import type { Dem } from '../../src/core/dem';
import { gridPointsFor } from '../../src/core/deformation/grid';
import { modelSpaceFor, modelToCrs } from '../../src/core/model-space';
import { applyBending, bendingFrame, BENDING_PRESETS, type Bending, type BendingPresetName } from '../../src/core/bending';
import {
  bendDisplacement, deformForProject, displacementFor, exportBytes, projectExtras, type DeformedProject,
} from '../../src/core/pipeline';
import { newProject, parseProject, withBending, type Project } from '../../src/core/project';

const FILE = fileURLToPath(new URL('../../../shared/data/samples/frontrange_srtmgl3.tif', import.meta.url));
const LEVEL = 1;
const GENERATOR = 'berann test';
/** Looking north: the foreground is the southern edge, the background the northern one (grid row 0). */
const DIRECTION = 0;

let dem: Dem;
let unbent: Project;
const bendings = {} as Record<BendingPresetName, Bending>;

/** One point handle lifting Longs Peak by 600 m, with a 15 km reach. */
function baseProject(d: Dem): Project {
  const ms = modelSpaceFor(d);
  const [X, Y] = modelToCrs(ms, 0, 0);
  return parseProject({
    ...newProject({ name: 'frontrange_srtmgl3.tif', sha256: 'f'.repeat(64), source: 'file' }, 'Front Range'),
    deformation: { method: 'idw', exponent: 2, alpha: 1, influenceRadius: 15000 },
    handles: [{ id: 'centre', kind: 'point', from: [X, Y, 2500], to: [X, Y, 3100] }],
  });
}

beforeAll(async () => {
  dem = await readDem(new Uint8Array(readFileSync(FILE)), { name: 'frontrange_srtmgl3.tif' });
  unbent = baseProject(dem);
  const frame = bendingFrame(gridPointsFor(dem), { axis: { direction: DIRECTION } });
  for (const name of ['flat', 'berann', 'horizonless'] as const) bendings[name] = BENDING_PRESETS[name](frame);
});

const glbOf = (r: DeformedProject, p: Project, opts: { bending?: boolean } = {}) =>
  exportBytes('glb', { dem: r.dem, displacement: displacementFor('glb', r), modelSpace: r.modelSpace, extras: projectExtras(p, { level: LEVEL, generator: GENERATOR, ...opts }) });

function positions(g: ParsedGlb): { pos: Float32Array; uv: Float32Array } {
  const p = g.json.meshes[0].primitives[0];
  return { pos: accessor(g, p.attributes.POSITION) as Float32Array, uv: accessor(g, p.attributes.TEXCOORD_0) as Float32Array };
}

/** Mean glTF-y (elevation) change of the vertices whose uv v ((row + ½) / h, 0 = north) lies in [v0, v1]. */
function meanRise(a: ParsedGlb, b: ParsedGlb, v0: number, v1: number): { mean: number; maxAbs: number } {
  const A = positions(a), B = positions(b);
  expect(B.pos.length).toBe(A.pos.length);
  // Same vertices in the same order: bending moves vertices, it never drops or reorders them.
  expect(B.uv.every((x, i) => x === A.uv[i])).toBe(true);
  let sum = 0, n = 0, maxAbs = 0;
  for (let k = 0; k < A.uv.length / 2; k++) {
    const v = A.uv[2 * k + 1];
    if (v < v0 || v > v1) continue;
    const dy = B.pos[3 * k + 1] - A.pos[3 * k + 1];
    sum += dy; n++; maxAbs = Math.max(maxAbs, Math.abs(dy));
  }
  expect(n).toBeGreaterThan(100);
  return { mean: sum / n, maxAbs };
}

describe('exports with the project\'s bending (Front Range, level 1)', () => {
  it('each preset gives a GLB the Khronos validator accepts, recording the bending in asset.extras', async () => {
    for (const name of ['flat', 'berann', 'horizonless'] as const) {
      const p = withBending(unbent, bendings[name]);
      const r = await deformForProject(dem, p, { level: LEVEL });
      expect(r.bending === null).toBe(name === 'flat');
      const bytes = glbOf(r, p);
      const report = await validate(bytes);
      const msgs = report.issues.messages.map((m) => `${m.severity}:${m.code} ${m.pointer ?? ''} ${m.message}`).join('\n');
      expect(report.issues.numErrors, `${name}\n${msgs}`).toBe(0);
      expect(report.issues.numWarnings, `${name}\n${msgs}`).toBe(0);
      const extras = parseGlb(bytes).json.asset.extras;
      if (name === 'flat') expect(extras.bending).toBeUndefined();
      else expect(extras.bending).toEqual(bendings[name]);
    }
  });

  it('Berann lowers the far end (convex), Horizonless raises it (concave); the foreground edge stays put', async () => {
    const plain = parseGlb(glbOf(await deformForProject(dem, unbent, { level: LEVEL }), unbent));
    const rises: Record<string, { far: number; mid: number; near: number; edge: number }> = {};
    for (const name of ['berann', 'horizonless'] as const) {
      const p = withBending(unbent, bendings[name]);
      const g = parseGlb(glbOf(await deformForProject(dem, p, { level: LEVEL }), p));
      rises[name] = {
        far: meanRise(plain, g, 0, 0.1).mean,
        mid: meanRise(plain, g, 0.45, 0.55).mean,
        near: meanRise(plain, g, 0.9, 1).mean,
        edge: meanRise(plain, g, 1 - 1 / g.json.asset.extras.grid.height, 1).maxAbs, // the southern row
      };
    }
    const L = bendingFrame(gridPointsFor(dem), { axis: { direction: DIRECTION } }).length;
    // The base falls by about 0.175·L at the background edge for Berann and rises by about 0.17·L for Horizonless
    // (docs/bending.md); the band's mean sits a little short of the edge.
    expect(rises.berann.far).toBeLessThan(-0.1 * L);
    expect(rises.berann.mid).toBeLessThan(0);
    expect(rises.berann.far).toBeLessThan(rises.berann.mid);
    expect(rises.berann.mid).toBeLessThan(rises.berann.near);
    expect(rises.horizonless.far).toBeGreaterThan(0.1 * L);
    expect(rises.horizonless.far).toBeGreaterThan(rises.horizonless.mid);
    expect(rises.horizonless.mid).toBeGreaterThan(rises.horizonless.near);
    // At s = 0 the base is not bent, the exaggeration is 1 and the horizon weight 0: the southern row stays put.
    // Level 1's southern vertices lie half a level-0 cell (~45 m) inside the level-0 frame, where Berann's
    // exaggeration already adds 0.5·h·45/L (< 1 m for h < 2.5 km); Horizonless has no exaggeration.
    expect(rises.berann.edge).toBeLessThan(1.5);
    expect(rises.horizonless.edge).toBeLessThan(0.2);
  });

  it('no section, a flat section and --no-bending give the bytes of the unbent pipeline', async () => {
    const r0 = await deformForProject(dem, unbent, { level: LEVEL });
    // What the pipeline wrote before bending existed: the local displacement and these six extras.
    const before = { generator: GENERATOR, project: 'Front Range', dem: 'frontrange_srtmgl3.tif', demSha256: 'f'.repeat(64), level: LEVEL, handles: 1 };
    const input = { dem: r0.dem, displacement: r0.displacement, modelSpace: r0.modelSpace };
    const reference = { glb: exportBytes('glb', { ...input, extras: before }), dem: exportBytes('dem', input), displacement: exportBytes('displacement', input) };
    const flat = withBending(unbent, bendings.flat);
    const berann = withBending(unbent, bendings.berann);
    const cases: [Project, { bending?: boolean }][] = [[unbent, {}], [flat, {}], [berann, { bending: false }]];
    for (const [p, opts] of cases) {
      const r = await deformForProject(dem, p, { level: LEVEL, ...opts });
      expect(r.bending).toBeNull();
      expect(displacementFor('glb', r)).toBe(r.displacement);
      expect(Buffer.from(glbOf(r, p, opts)).equals(Buffer.from(reference.glb))).toBe(true);
      for (const f of ['dem', 'displacement'] as const) {
        const bytes = exportBytes(f, { dem: r.dem, displacement: displacementFor(f, r), modelSpace: r.modelSpace });
        expect(Buffer.from(bytes).equals(Buffer.from(reference[f]))).toBe(true);
      }
    }
    // The displacement GeoTIFF is the local deformation alone, bent project or not.
    const rb = await deformForProject(dem, berann, { level: LEVEL });
    expect(rb.bending).not.toBeNull();
    const disp = exportBytes('displacement', { dem: rb.dem, displacement: displacementFor('displacement', rb), modelSpace: rb.modelSpace });
    expect(Buffer.from(disp).equals(Buffer.from(reference.displacement))).toBe(true);
    expect(Buffer.from(glbOf(rb, berann)).equals(Buffer.from(reference.glb))).toBe(false);
  });

  it('the deformed DEM with bending reads back with geotiff.js, lowered toward the background', async () => {
    const p = withBending(unbent, bendings.berann);
    const r = await deformForProject(dem, p, { level: LEVEL });
    const read = async (bytes: Uint8Array) => {
      const img = await (await readGeoTiff(bytes)).getImage();
      const z = (await img.readRasters({ interleave: false }))[0] as ArrayLike<number>;
      const nodata = img.getGDALNoData();
      return { w: img.getWidth(), h: img.getHeight(), z: Array.from(z, (v) => (nodata !== null && v === nodata ? NaN : v)) };
    };
    const bent = await read(exportBytes('dem', { dem: r.dem, displacement: displacementFor('dem', r), modelSpace: r.modelSpace }));
    const flat = await read(exportBytes('dem', { dem: r.dem, displacement: r.displacement, modelSpace: r.modelSpace }));
    expect([bent.w, bent.h]).toEqual([r.dem.width, r.dem.height]);
    const rowMean = (g: typeof bent, r0: number, r1: number) => {
      let s = 0, n = 0;
      for (let row = r0; row < r1; row++) for (let col = 0; col < g.w; col++) {
        const a = g.z[row * g.w + col], b = flat.z[row * g.w + col];
        if (Number.isFinite(a) && Number.isFinite(b)) { s += a - b; n++; }
      }
      expect(n).toBeGreaterThan(g.w);
      return s / n;
    };
    const h = bent.h;
    // Row 0 is north, the background. Its last cells may be empty: bending shortens the extent along the axis.
    expect(rowMean(bent, Math.round(0.05 * h), Math.round(0.15 * h))).toBeLessThan(-1000);
    expect(Math.abs(rowMean(bent, h - 5, h))).toBeLessThan(5);
  });
});

describe('the bending frame comes from the finest level', () => {
  it('a pyramid level is bent with the level-0 frame, and bendDisplacement is applyBending', async () => {
    const p = withBending(unbent, bendings.berann);
    const r = await deformForProject(dem, p, { level: 2 });
    // In the level's model space (its origin may differ from level 0's in the last bits).
    const finest = bendingFrame(gridPointsFor(dem, r.modelSpace), bendings.berann);
    const own = bendingFrame(r.grid, bendings.berann);
    expect(r.bending!.frame).toEqual(finest);
    // The level's own frame would differ (its corner vertices and lowest cell are not the finest level's).
    expect(own.sMin !== finest.sMin || own.base !== finest.base).toBe(true);
    const fractions: number[] = [];
    const total = bendDisplacement(r.grid, r.displacement, r.bending, (f) => fractions.push(f));
    const expected = applyBending(r.grid, r.displacement, bendings.berann, r.bending!);
    expect(total.dz).toEqual(expected.dz);
    expect(total.dx).toEqual(expected.dx);
    expect(total.dy).toEqual(expected.dy);
    expect(fractions.at(-1)).toBe(1);
    expect(fractions).toEqual([...fractions].sort((a, b) => a - b));
    // The local displacement is not overwritten.
    expect(total.dz).not.toBe(r.displacement.dz);
    expect(r.displacement.dz.some((v, i) => v !== total.dz[i])).toBe(true);
  });
});
