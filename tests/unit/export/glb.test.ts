import { describe, it, expect } from 'vitest';
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { encode } from 'fast-png';
import { exportGlb } from '../../../src/core/export/glb';
import { gridToModelTransform, gridToModel, modelSpaceFor } from '../../../src/core/model-space';
import { deformGridReference } from '../../../src/core/deformation/reference';
import { gridPointsFor } from '../../../src/core/deformation/grid';
import { DEFAULT_PARAMS } from '../../../src/core/deformation/params';
import type { ControlPoint } from '../../../src/core/handle';
import { DemError, type Dem } from '../../../src/core/dem';
import { accessor, parseGlb, readTiffDem, syntheticDem, validate, zeroDisplacement, UTM30, type ParsedGlb } from './helpers';

/** A baseline JPEG of one grey 8×8 block cropped to 1×1, assembled by hand: JFIF APP0, a flat quantisation table,
 *  SOF0 1×1 with one component, one-code DC and AC Huffman tables (category 0 / EOB), and a scan of two 0 bits.
 *  Chromium decodes it to one grey pixel (128, 128, 128). */
const JPEG_1x1 = new Uint8Array([
  0xff, 0xd8,
  0xff, 0xe0, 0x00, 0x10, 0x4a, 0x46, 0x49, 0x46, 0x00, 0x01, 0x01, 0x00, 0x00, 0x01, 0x00, 0x01, 0x00, 0x00,
  0xff, 0xdb, 0x00, 0x43, 0x00, ...new Array<number>(64).fill(1),
  0xff, 0xc0, 0x00, 0x0b, 0x08, 0x00, 0x01, 0x00, 0x01, 0x01, 0x01, 0x11, 0x00,
  0xff, 0xc4, 0x00, 0x14, 0x00, 0x01, ...new Array<number>(15).fill(0), 0x00,
  0xff, 0xc4, 0x00, 0x14, 0x10, 0x01, ...new Array<number>(15).fill(0), 0x00,
  0xff, 0xda, 0x00, 0x08, 0x01, 0x01, 0x00, 0x00, 0x3f, 0x00,
  0x3f,
  0xff, 0xd9,
]);

function tinyPng(): Uint8Array {
  const data = new Uint8Array([255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255]);
  return encode({ width: 2, height: 2, data, channels: 3, depth: 8 });
}

function primitive(g: ParsedGlb, mesh = 0): { pos: Float32Array; nrm: Float32Array; uv: Float32Array; idx: Uint32Array | Uint16Array } {
  const p = g.json.meshes[mesh].primitives[0];
  return {
    pos: accessor(g, p.attributes.POSITION) as Float32Array,
    nrm: accessor(g, p.attributes.NORMAL) as Float32Array,
    uv: accessor(g, p.attributes.TEXCOORD_0) as Float32Array,
    idx: accessor(g, p.indices) as Uint32Array | Uint16Array,
  };
}

/** Index of the vertex whose uv is that of grid cell (col, row), u = (col + ½)/w, v = (row + ½)/h, or −1. */
function vertexAt(uv: Float32Array, w: number, h: number, col: number, row: number): number {
  for (let k = 0; k < uv.length / 2; k++) {
    if (Math.abs(uv[2 * k] - (col + 0.5) / w) < 1e-7 && Math.abs(uv[2 * k + 1] - (row + 0.5) / h) < 1e-7) return k;
  }
  return -1;
}

function faceNormalsY(pos: Float32Array, idx: ArrayLike<number>): number[] {
  const ys: number[] = [];
  for (let t = 0; t < idx.length; t += 3) {
    const a = idx[t], b = idx[t + 1], c = idx[t + 2];
    const ux = pos[3 * b] - pos[3 * a], uz = pos[3 * b + 2] - pos[3 * a + 2];
    const vx = pos[3 * c] - pos[3 * a], vz = pos[3 * c + 2] - pos[3 * a + 2];
    ys.push(uz * vx - ux * vz); // y component of (b − a) × (c − a)
  }
  return ys;
}

async function expectValid(bytes: Uint8Array): Promise<string[]> {
  const r = await validate(bytes);
  const msgs = r.issues.messages.map((m) => `${m.severity}:${m.code} ${m.pointer ?? ''} ${m.message}`);
  expect(r.issues.numErrors, msgs.join('\n')).toBe(0);
  expect(r.issues.numWarnings, msgs.join('\n')).toBe(0);
  return r.issues.messages.map((m) => m.code);
}

describe('exportGlb geometry', () => {
  const w = 5, h = 4;
  const dem = syntheticDem(w, h, (c, r) => 100 + 10 * c + 3 * r);
  const ms = modelSpaceFor(dem);
  const a = gridToModelTransform(dem, ms);

  it('places each vertex at its model position plus displacement, with uv from the original grid', async () => {
    const d = zeroDisplacement(w, h);
    const moved = 1 * w + 2; // row 1, col 2
    d.dx[moved] = 7.5; d.dy[moved] = -4.25; d.dz[moved] = 12;
    const glb = exportGlb({ dem, displacement: d, modelSpace: ms });
    const g = parseGlb(glb);
    const { pos, uv, idx } = primitive(g);
    expect(pos.length / 3).toBe(w * h);
    expect(idx.length / 3).toBe(2 * (w - 1) * (h - 1));
    expect(idx).toBeInstanceOf(Uint32Array);
    expect(g.json.accessors[g.json.meshes[0].primitives[0].indices].componentType).toBe(5125);

    const k = vertexAt(uv, w, h, 2, 1);
    expect(k).toBeGreaterThanOrEqual(0);
    const [mx, my] = gridToModel(a, 2, 1);
    expect(pos[3 * k]).toBeCloseTo(mx + 7.5, 4);
    expect(pos[3 * k + 1]).toBeCloseTo(dem.elevations[moved] + 12, 4);
    expect(pos[3 * k + 2]).toBeCloseTo(-(my - 4.25), 4);
    expect([uv[2 * k], uv[2 * k + 1]]).toEqual([Math.fround(2.5 / w), Math.fround(1.5 / h)]);
    await expectValid(glb);
  });

  it('uses +X east, +Y up, −Z north about the model origin', () => {
    const glb = exportGlb({ dem, displacement: zeroDisplacement(w, h), modelSpace: ms });
    const { pos, uv } = primitive(parseGlb(glb));
    const nw = vertexAt(uv, w, h, 0, 0), se = vertexAt(uv, w, h, w - 1, h - 1);
    expect(pos[3 * nw + 2]).toBeLessThan(0); // north of the origin: negative z
    expect(pos[3 * nw]).toBeLessThan(0); // west: negative x
    expect(pos[3 * se + 2]).toBeGreaterThan(0);
    expect(pos[3 * se]).toBeGreaterThan(0);
    // 30 m cells, origin at the extent centre (75 m from the west edge, 60 m from the north edge); the NW vertex is
    // at its cell centre, 15 m in from both edges.
    expect(pos[3 * nw]).toBeCloseTo(-60, 6);
    expect(pos[3 * nw + 2]).toBeCloseTo(-45, 6);
    expect(pos[3 * nw + 1]).toBe(100);
  });

  it('records how to get back to CRS coordinates in asset.extras', () => {
    const glb = exportGlb({ dem, displacement: zeroDisplacement(w, h), modelSpace: ms, extras: { project: 'Test', handles: 3 } });
    const g = parseGlb(glb);
    const { pos, uv } = primitive(g);
    const x = g.json.asset.extras;
    expect(g.json.asset.generator).toBe('Berann');
    expect(x.project).toBe('Test');
    expect(x.handles).toBe(3);
    expect(x.crs).toEqual({ epsg: 32632, wkt: null });
    expect(x.origin).toEqual({ crs: ms.origin, elevation: 0 });
    expect(x.modelSpace).toEqual({ kind: 'projected', origin: ms.origin, scale: ms.scale });
    expect(x.axes).toBe('+X east, +Y up, −Z north, metres');
    // docs/gltf.md: X = x / scale[0] + origin[0], Y = −z / scale[1] + origin[1].
    const k = vertexAt(uv, w, h, 3, 2);
    const X = pos[3 * k] / x.modelSpace.scale[0] + x.origin.crs[0];
    const Y = -pos[3 * k + 2] / x.modelSpace.scale[1] + x.origin.crs[1];
    expect(X).toBeCloseTo(UTM30.transform[0] + 3.5 * 30, 6);
    expect(Y).toBeCloseTo(UTM30.transform[3] - 2.5 * 30, 6);
  });

  it('gives unit normals pointing straight up on flat ground, and counter-clockwise faces seen from above', () => {
    const flat = syntheticDem(6, 6, () => 500);
    const glb = exportGlb({ dem: flat, displacement: zeroDisplacement(6, 6), modelSpace: modelSpaceFor(flat) });
    const { pos, nrm, idx } = primitive(parseGlb(glb));
    for (let k = 0; k < nrm.length / 3; k++) {
      expect(Math.hypot(nrm[3 * k], nrm[3 * k + 1], nrm[3 * k + 2])).toBeCloseTo(1, 6);
      expect(nrm[3 * k + 1]).toBeCloseTo(1, 6);
    }
    for (const y of faceNormalsY(pos, idx)) expect(y).toBeGreaterThan(0);
  });

  it('tilts normals away from the slope and keeps them unit length on a deformed surface', () => {
    // z rises 10 m per 30 m cell eastwards: the normal leans west (−x), by atan(1/3).
    const d = zeroDisplacement(w, h);
    d.dz[2 * w + 2] = 40; // a bump: normals must still be unit length
    const glb = exportGlb({ dem, displacement: d, modelSpace: ms });
    const { nrm, uv } = primitive(parseGlb(glb));
    for (let k = 0; k < nrm.length / 3; k++) expect(Math.hypot(nrm[3 * k], nrm[3 * k + 1], nrm[3 * k + 2])).toBeCloseTo(1, 6);
    const k = vertexAt(uv, w, h, 0, 0);
    expect(nrm[3 * k]).toBeLessThan(0);
    expect(nrm[3 * k + 1]).toBeGreaterThan(0.9);
  });

  it('keeps faces up on a south-up grid (positive row spacing)', async () => {
    const southUp = syntheticDem(4, 4, (c, r) => c * r, { ...UTM30, transform: [500000, 30, 0, 4100000, 0, 30] });
    const glb = exportGlb({ dem: southUp, displacement: zeroDisplacement(4, 4), modelSpace: modelSpaceFor(southUp) });
    const { pos, nrm, uv, idx } = primitive(parseGlb(glb));
    for (const y of faceNormalsY(pos, idx)) expect(y).toBeGreaterThan(0);
    for (let k = 0; k < nrm.length / 3; k++) expect(nrm[3 * k + 1]).toBeGreaterThan(0);
    // row 0 is now the southern edge: positive z.
    expect(pos[3 * vertexAt(uv, 4, 4, 0, 0) + 2]).toBeGreaterThan(0);
    await expectValid(glb);
  });
});

describe('exportGlb holes', () => {
  it('drops triangles with a nodata corner and the vertices no triangle uses', async () => {
    const w = 5, h = 4;
    const dem = syntheticDem(w, h, (c, r) => c + r);
    dem.elevations[1 * w + 2] = NaN; // interior vertex (2, 1): its 6 triangles go
    dem.elevations[0 * w + 3] = NaN; // top-edge vertex (3, 0): 3 triangles, 2 of them shared with (2, 1)
    const glb = exportGlb({ dem, displacement: zeroDisplacement(w, h), modelSpace: modelSpaceFor(dem) });
    const g = parseGlb(glb);
    const { pos, uv, idx } = primitive(g);
    expect(idx.length / 3).toBe(24 - 7);
    // (4, 0) lost the triangle (3,0)-(3,1)-(4,0) but keeps (4,0)-(3,1)-(4,1), so only the two nodata vertices go.
    expect(pos.length / 3).toBe(w * h - 2);
    expect(vertexAt(uv, w, h, 2, 1)).toBe(-1);
    expect(vertexAt(uv, w, h, 3, 0)).toBe(-1);
    expect(pos.every((v) => Number.isFinite(v))).toBe(true);
    const usedBy = new Set(idx);
    expect(usedBy.size).toBe(pos.length / 3);
    expect(Math.max(...idx)).toBe(pos.length / 3 - 1);
    await expectValid(glb);
  });

  it('drops an isolated valid vertex', () => {
    const dem = syntheticDem(3, 3, () => 1);
    for (const i of [1, 3, 4]) dem.elevations[i] = NaN; // (0,0) now has no triangle at all
    const { uv, pos } = primitive(parseGlb(exportGlb({ dem, displacement: zeroDisplacement(3, 3), modelSpace: modelSpaceFor(dem) })));
    expect(vertexAt(uv, 3, 3, 0, 0)).toBe(-1);
    // The only triangle left is (2,1)-(1,2)-(2,2); the valid corners (2,0) and (0,2) are unused as well.
    expect(pos.length / 3).toBe(3);
    expect(vertexAt(uv, 3, 3, 2, 0)).toBe(-1);
  });

  it('refuses a DEM with no complete cell, a 1-row DEM and bad tile sizes, in plain words', () => {
    const empty = syntheticDem(3, 3, () => NaN);
    const ms = modelSpaceFor(empty);
    expect(() => exportGlb({ dem: empty, displacement: zeroDisplacement(3, 3), modelSpace: ms })).toThrow(DemError);
    const line = syntheticDem(5, 1, () => 1);
    expect(() => exportGlb({ dem: line, displacement: zeroDisplacement(5, 1), modelSpace: ms })).toThrow(/at least 2×2/);
    const ok = syntheticDem(3, 3, () => 1);
    expect(() => exportGlb({ dem: ok, displacement: zeroDisplacement(3, 3), modelSpace: ms, tileVertices: 70000 })).toThrow(/65535/);
    expect(() => exportGlb({ dem: ok, displacement: zeroDisplacement(2, 3), modelSpace: ms })).toThrow(/does not match/);
  });
});

describe('exportGlb tiles', () => {
  it('splits into square tiles sharing their borders, with 16-bit indices and seamless normals', async () => {
    const w = 11, h = 8;
    const dem = syntheticDem(w, h, (c, r) => 50 * Math.sin(c / 2) + 20 * r);
    const ms = modelSpaceFor(dem);
    const glb = exportGlb({ dem, displacement: zeroDisplacement(w, h), modelSpace: ms, tileVertices: 20 }); // 4×4 tiles
    const g = parseGlb(glb);
    // step 3 cells: rows 0-3, 3-6, 6-7; cols 0-3, 3-6, 6-9, 9-10 → 3 × 4 tiles.
    expect(g.json.meshes.length).toBe(12);
    expect(g.json.nodes[0].children.length).toBe(12);
    const names = g.json.nodes.slice(1).map((n: { name: string }) => n.name);
    expect(names).toContain('tile_r0_c0');
    expect(names).toContain('tile_r2_c3');
    let triangles = 0;
    const seen = new Map<string, number[]>();
    for (let m = 0; m < g.json.meshes.length; m++) {
      const { pos, nrm, uv, idx } = primitive(g, m);
      expect(pos.length / 3).toBeLessThanOrEqual(20);
      expect(idx).toBeInstanceOf(Uint16Array);
      triangles += idx.length / 3;
      for (let k = 0; k < pos.length / 3; k++) {
        const key = `${Math.round(uv[2 * k] * w - 0.5)},${Math.round(uv[2 * k + 1] * h - 0.5)}`;
        const v = [pos[3 * k], pos[3 * k + 1], pos[3 * k + 2], nrm[3 * k], nrm[3 * k + 1], nrm[3 * k + 2]];
        const prev = seen.get(key);
        if (prev) expect(v).toEqual(prev); // a border vertex is the same in both tiles
        else seen.set(key, v);
      }
    }
    expect(triangles).toBe(2 * (w - 1) * (h - 1));
    expect(seen.size).toBe(w * h);
    const single = primitive(parseGlb(exportGlb({ dem, displacement: zeroDisplacement(w, h), modelSpace: ms })));
    const k = vertexAt(single.uv, w, h, 3, 3); // a vertex on four tiles' corner
    expect(seen.get('3,3')!.slice(3)).toEqual(Array.from(single.nrm.slice(3 * k, 3 * k + 3)));
    await expectValid(glb);
  });

  it('leaves out a tile without data', async () => {
    const w = 7, h = 4;
    const dem = syntheticDem(w, h, (c) => (c >= 4 ? NaN : c)); // tiles of 4×4 vertices: cols 0-3, 3-6
    const g = parseGlb(exportGlb({ dem, displacement: zeroDisplacement(w, h), modelSpace: modelSpaceFor(dem), tileVertices: 16 }));
    expect(g.json.meshes.map((m: { name: string }) => m.name)).toEqual(['tile_r0_c0']);
    expect(g.json.nodes[0].children).toEqual([1]);
  });

  it('accepts the largest 16-bit tile (65535 vertices) on a grid bigger than one tile', async () => {
    const w = 300, h = 260;
    const dem = syntheticDem(w, h, (c, r) => (c * r) % 17);
    const glb = exportGlb({ dem, displacement: zeroDisplacement(w, h), modelSpace: modelSpaceFor(dem), tileVertices: 65535 });
    const g = parseGlb(glb);
    expect(g.json.meshes.length).toBe(4); // 255² vertices per tile
    for (let m = 0; m < 4; m++) expect(primitive(g, m).pos.length / 3).toBeLessThanOrEqual(65535);
    await expectValid(glb);
  });
});

describe('exportGlb textures', () => {
  const dem = syntheticDem(4, 3, (c, r) => c * r);
  const ms = modelSpaceFor(dem);

  for (const [mimeType, bytes] of [['image/png', tinyPng()], ['image/jpeg', JPEG_1x1]] as const) {
    it(`embeds a ${mimeType} texture the validator accepts`, async () => {
      const glb = exportGlb({ dem, displacement: zeroDisplacement(4, 3), modelSpace: ms, texture: { bytes, mimeType } });
      const g = parseGlb(glb);
      expect(g.json.images).toEqual([{ bufferView: expect.any(Number), mimeType }]);
      const bv = g.json.bufferViews[g.json.images[0].bufferView];
      expect(bv.byteOffset % 4).toBe(0);
      expect(Array.from(g.bin.subarray(bv.byteOffset, bv.byteOffset + bv.byteLength))).toEqual(Array.from(bytes));
      expect(g.json.materials[0].pbrMetallicRoughness.baseColorTexture).toEqual({ index: 0 });
      expect(g.json.textures).toEqual([{ sampler: 0, source: 0 }]);
      const codes = await expectValid(glb);
      expect(codes).not.toContain('UNUSED_OBJECT'); // TEXCOORD_0 is used by the texture
    });
  }

  it('refuses texture bytes that are not the declared image type', () => {
    const d = zeroDisplacement(4, 3);
    expect(() => exportGlb({ dem, displacement: d, modelSpace: ms, texture: { bytes: JPEG_1x1, mimeType: 'image/png' } })).toThrow(/not a PNG image \(it is a JPEG\)/);
    expect(() => exportGlb({ dem, displacement: d, modelSpace: ms, texture: { bytes: new Uint8Array(0), mimeType: 'image/jpeg' } })).toThrow(DemError);
  });

  it('without a texture writes a plain grey, non-metallic, rough, single-sided material', async () => {
    const g = parseGlb(exportGlb({ dem, displacement: zeroDisplacement(4, 3), modelSpace: ms }));
    expect(g.json.images).toBeUndefined();
    const m = g.json.materials[0];
    expect(m.pbrMetallicRoughness.metallicFactor).toBe(0);
    expect(m.pbrMetallicRoughness.roughnessFactor).toBe(1);
    expect(m.doubleSided).toBe(false);
  });
});

describe('exportGlb texture coordinates', () => {
  /** For every vertex: its uv, and the fraction of the DEM's extent (west→east, north→south) where its undeformed
   *  CRS position lies, recovered from the positions and asset.extras alone (docs/gltf.md). */
  function uvAndExtentFraction(dem: Dem): Array<{ u: number; v: number; fx: number; fy: number }> {
    const g = parseGlb(exportGlb({ dem, displacement: zeroDisplacement(dem.width, dem.height), modelSpace: modelSpaceFor(dem) }));
    const { pos, uv } = primitive(g);
    const x = g.json.asset.extras;
    const t = dem.georef.transform;
    const west = t[0], north = t[3], east = t[0] + dem.width * t[1], south = t[3] + dem.height * t[5];
    const out = [];
    for (let k = 0; k < pos.length / 3; k++) {
      const X = pos[3 * k] / x.modelSpace.scale[0] + x.origin.crs[0];
      const Y = -pos[3 * k + 2] / x.modelSpace.scale[1] + x.origin.crs[1];
      out.push({ u: uv[2 * k], v: uv[2 * k + 1], fx: (X - west) / (east - west), fy: (north - Y) / (north - south) });
    }
    return out;
  }

  it('puts each vertex where an image covering the DEM\'s extent shows its cell centre (the preview\'s (col + ½)/width)', () => {
    const w = 5, h = 4;
    const dem = syntheticDem(w, h, (c, r) => 100 + c + r);
    const pts = uvAndExtentFraction(dem);
    expect(pts.length).toBe(w * h);
    for (const p of pts) {
      expect(p.u).toBeCloseTo(p.fx, 6);
      expect(p.v).toBeCloseTo(p.fy, 6); // v = 0 is the north edge: glTF's uv origin is the image's top-left
    }
    // The NW vertex is half a cell in from the image's corner, not on it; the SE one half a cell short of the other.
    const nw = pts.find((p) => p.fx < 0.5 / w + 1e-9 && p.fy < 0.5 / h + 1e-9)!;
    expect([nw.u, nw.v]).toEqual([Math.fround(0.5 / w), Math.fround(0.5 / h)]);
    const u = pts.map((p) => p.u), v = pts.map((p) => p.v);
    expect(Math.max(...u)).toBe(Math.fround((w - 0.5) / w));
    expect(Math.max(...v)).toBe(Math.fround((h - 0.5) / h));
    // In an image of the DEM's size, the vertex of cell (col, row) sits on the centre of pixel (col, row).
    for (const p of pts) {
      expect(Math.abs(p.u * w - 0.5 - Math.round(p.u * w - 0.5))).toBeLessThan(1e-5);
      expect(Math.abs(p.v * h - 0.5 - Math.round(p.v * h - 0.5))).toBeLessThan(1e-5);
    }
  });

  it('does the same on a real UTM DEM crop with voids, and says so in asset.extras', async () => {
    const dem = await readTiffDem('test/srtm3_N00E010_utm32n.tif', [100, 200, 190, 260]);
    for (const p of uvAndExtentFraction(dem)) {
      expect(Math.abs(p.u - p.fx)).toBeLessThan(1e-6);
      expect(Math.abs(p.v - p.fy)).toBeLessThan(1e-6);
    }
    const g = parseGlb(exportGlb({ dem, displacement: zeroDisplacement(dem.width, dem.height), modelSpace: modelSpaceFor(dem) }));
    expect(g.json.asset.extras.texcoord).toMatch(/^u = \(col \+ 0\.5\)\/width, v = \(row \+ 0\.5\)\/height/);
  });

  it('matches the app preview\'s drape coordinates (shaders/terrain.vert.glsl, image row 0 at v = 0)', () => {
    const vert = readFileSync(fileURLToPath(new URL('../../../shaders/terrain.vert.glsl', import.meta.url)), 'utf8');
    expect(vert).toContain('vUv = (grid + 0.5) / uGridSize;');
    const render = readFileSync(fileURLToPath(new URL('../../../src/render/index.ts', import.meta.url)), 'utf8');
    expect(render).toMatch(/flipY = false/);
  });
});

describe('exportGlb on real DEMs', () => {
  function handlesFor(dem: Dem): ControlPoint[] {
    const ms = modelSpaceFor(dem);
    const a = gridToModelTransform(dem, ms);
    const [px, py] = gridToModel(a, dem.width * 0.4, dem.height * 0.5);
    const [fx, fy] = gridToModel(a, dem.width * 0.1, dem.height * 0.1);
    const cell = Math.hypot(a[1], a[4]);
    return [
      { kind: 'point', p: [px, py, 1000], q: [px + 3 * cell, py + 2 * cell, 1500], radius: 0, strength: 0 },
      { kind: 'point', p: [fx, fy, 500], q: [fx, fy, 500], radius: 0, strength: 0 },
    ];
  }

  it('exports the EU-DEM float grid with nodata, deformed, single and tiled, without validator errors', async () => {
    const dem = await readTiffDem('test/eudem_subset_N2000000E4000000_epsg3035.tif');
    const holes = dem.elevations.filter((z) => z !== z).length;
    expect(holes).toBeGreaterThan(0);
    const ms = modelSpaceFor(dem);
    const d = deformGridReference(gridPointsFor(dem, ms), handlesFor(dem), DEFAULT_PARAMS);
    const single = exportGlb({ dem, displacement: d, modelSpace: ms });
    await expectValid(single);
    const { pos, idx } = primitive(parseGlb(single));
    expect(pos.length / 3).toBeLessThan(dem.width * dem.height);
    expect(pos.every((v) => Number.isFinite(v))).toBe(true);
    expect(idx.length / 3).toBeLessThan(2 * 41 * 41);
    await expectValid(exportGlb({ dem, displacement: d, modelSpace: ms, tileVertices: 256 }));
  });

  it('exports a crop of the Everest DEM with voids, textured and tiled, without validator errors', async () => {
    const dem = await readTiffDem('test/everest_srtm3_lzw.tif', [500, 500, 620, 600]);
    expect(dem.elevations.some((z) => z !== z)).toBe(true);
    const ms = modelSpaceFor(dem);
    const d = deformGridReference(gridPointsFor(dem, ms), handlesFor(dem), DEFAULT_PARAMS);
    const progress: number[] = [];
    const glb = exportGlb({ dem, displacement: d, modelSpace: ms, tileVertices: 4096, texture: { bytes: tinyPng(), mimeType: 'image/png' }, onProgress: (f) => progress.push(f) });
    await expectValid(glb);
    expect(progress.at(-1)).toBe(1);
    for (let k = 1; k < progress.length; k++) expect(progress[k]).toBeGreaterThanOrEqual(progress[k - 1]);
    const g = parseGlb(glb);
    expect(g.json.asset.extras.crs.epsg).toBe(4326);
    expect(g.json.asset.extras.modelSpace.kind).toBe('geographic-local');
  });
});
