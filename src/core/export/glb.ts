/**
 * The deformed terrain as a binary glTF 2.0 (GLB) file, written by hand straight into one preallocated buffer: the
 * CLI exports multi-million-vertex DEMs and a generic glTF library costs several copies of every array.
 * The convention other programs rely on (axes, origin, uv, tiles, holes) is docs/gltf.md.
 *
 * glTF (x, y, z) = (model x, elevation, −model y) in metres; the origin is the model-space origin (the DEM extent
 * centre) at elevation 0. Each grid cell is two triangles split along the diagonal from (col+1, row) to (col, row+1),
 * the same split the deformed-DEM export rasterises; a triangle with a nodata corner is dropped, and so is every
 * vertex no triangle uses. TEXCOORD_0 is the vertex's ORIGINAL grid position, so a draped image follows the terrain:
 * u = (col + ½)/width, v = (row + ½)/height, the cell centre in an image that covers the DEM's extent (the app's
 * preview samples its drape at the same point, shaders/terrain.vert.glsl).
 */
import { type Dem, DemError } from '../dem';
import type { Displacement } from '../deformation/reference';
import { gridToModelTransform, type ModelSpace } from '../model-space';

export interface GlbInput {
  /** The DEM at the exported level (NaN = nodata ⇒ holes). */
  dem: Dem;
  /** dx, dy, dz per vertex in model metres (src/core/deformation/reference.ts). */
  displacement: Displacement;
  modelSpace: ModelSpace;
  texture?: { bytes: Uint8Array; mimeType: 'image/png' | 'image/jpeg' } | null;
  /** Split into square tiles of at most this many vertices (4 … 65535), with 16-bit indices; null = one mesh with
   *  32-bit indices. */
  tileVertices?: number | null;
  /** Merged into asset.extras (project name, handle count, …). The georeferencing keys written here win. */
  extras?: Record<string, unknown>;
  onProgress?: (fraction: number) => void;
}

export const GLB_AXES = '+X east, +Y up, −Z north, metres';
export const MAX_TILE_VERTICES = 65535;
/** asset.extras.texcoord: the UV convention (docs/gltf.md). */
export const GLB_TEXCOORD =
  'u = (col + 0.5)/width, v = (row + 0.5)/height of the undeformed grid (cell centres in an image covering the DEM\'s extent, as the app\'s preview drapes it); v = 0 is the top edge of row 0 (north for a north-up DEM)';

const GL = {
  FLOAT: 5126, UNSIGNED_SHORT: 5123, UNSIGNED_INT: 5125,
  ARRAY_BUFFER: 34962, ELEMENT_ARRAY_BUFFER: 34963,
  TRIANGLES: 4, LINEAR: 9729, LINEAR_MIPMAP_LINEAR: 9987, CLAMP_TO_EDGE: 33071,
} as const;

const GLB_MAGIC = 0x46546c67; // "glTF"
const CHUNK_JSON = 0x4e4f534a;
const CHUNK_BIN = 0x004e4942;

/** A rectangle of grid vertices, rows r0…r1 and cols c0…c1 inclusive, exported as one mesh. */
interface Block {
  name: string;
  tileRow: number | null;
  tileCol: number | null;
  r0: number; r1: number; c0: number; c1: number;
  /** Per block vertex: 0 = unused, otherwise 1 + its index in the compacted vertex arrays. */
  remap: Int32Array;
  vertices: number;
  triangles: number;
  min: [number, number, number];
  max: [number, number, number];
}

export function exportGlb(input: GlbInput): Uint8Array {
  const { dem, displacement: d, modelSpace: ms } = input;
  const { width: w, height: h } = dem;
  const progress = input.onProgress ?? (() => {});
  if (w < 2 || h < 2) throw new DemError(`${dem.name} is ${w}×${h} cells; a terrain mesh needs at least 2×2.`);
  if (d.width !== w || d.height !== h) {
    throw new DemError(`The displacement (${d.width}×${d.height}) does not match ${dem.name} (${w}×${h}).`);
  }
  const tileVertices = input.tileVertices ?? null;
  if (tileVertices !== null && !(Number.isInteger(tileVertices) && tileVertices >= 4 && tileVertices <= MAX_TILE_VERTICES)) {
    throw new DemError(`Tiles must have between 4 and ${MAX_TILE_VERTICES} vertices, not ${tileVertices}.`);
  }

  if (input.texture) checkTexture(input.texture);

  const a = gridToModelTransform(dem, ms);
  // With x east and z = −north, a north-up grid (row down = south = +z) is counter-clockwise seen from +Y in the
  // order (i00, i01, i10); a grid whose transform has the other handedness needs the opposite order to face up.
  const flip = a[1] * a[5] - a[2] * a[4] > 0;

  const n = w * h;
  const pos = new Float32Array(3 * n);
  const valid = new Uint8Array(n);
  const z0 = dem.elevations;
  const [a0, a1, a2, a3, a4, a5] = a;
  const { dx, dy, dz } = d;
  for (let row = 0, i = 0; row < h; row++) {
    const xr = a0 + row * a2, yr = a3 + row * a5;
    for (let col = 0; col < w; col++, i++) {
      const x = xr + col * a1 + dx[i];
      const y = yr + col * a4 + dy[i];
      const z = z0[i] + dz[i];
      if (!(Number.isFinite(x) && Number.isFinite(y) && Number.isFinite(z))) continue;
      valid[i] = 1;
      pos[3 * i] = x;
      pos[3 * i + 1] = z;
      pos[3 * i + 2] = -y;
    }
  }
  progress(0.15);
  const nrm = vertexNormals(pos, valid, w, h, flip);
  progress(0.35);

  const blocks = planBlocks(w, h, tileVertices).map((b) => planBlock(b, pos, valid, w)).filter((b) => b.triangles > 0);
  if (blocks.length === 0) throw new DemError(`${dem.name} has no complete grid cell with data; there is no surface to export.`);
  progress(0.45);

  const index16 = tileVertices !== null;
  const json = buildJson(input, blocks, index16, a);
  const jsonBytes = new TextEncoder().encode(JSON.stringify(json.doc));
  const jsonLen = align4(jsonBytes.length);
  const binLen = json.binLength;
  const total = 12 + 8 + jsonLen + 8 + binLen;
  if (total > 0xffffffff) throw new DemError(`The GLB for ${dem.name} would exceed 4 GiB; export it in tiles of a coarser level.`);

  const out = new Uint8Array(total);
  const view = new DataView(out.buffer);
  view.setUint32(0, GLB_MAGIC, true);
  view.setUint32(4, 2, true);
  view.setUint32(8, total, true);
  view.setUint32(12, jsonLen, true);
  view.setUint32(16, CHUNK_JSON, true);
  out.set(jsonBytes, 20);
  out.fill(0x20, 20 + jsonBytes.length, 20 + jsonLen); // JSON chunk is padded with spaces
  const binStart = 20 + jsonLen + 8;
  view.setUint32(20 + jsonLen, binLen, true);
  view.setUint32(24 + jsonLen, CHUNK_BIN, true);

  blocks.forEach((b, k) => {
    const v = json.views[k];
    writeBlock(b, pos, nrm, valid, w, h, flip, out, binStart, v, index16);
    progress(0.45 + 0.55 * ((k + 1) / blocks.length));
  });
  if (input.texture) out.set(input.texture.bytes, binStart + json.imageOffset);
  return out;
}

/** Area-weighted face normals accumulated per vertex (the cross product's length is twice the area), normalised;
 *  a vertex without any face gets straight up. Both triangles of a cell are done together so each corner is read
 *  once per cell and the shared diagonal gets one sum. */
function vertexNormals(pos: Float32Array, valid: Uint8Array, w: number, h: number, flip: boolean): Float32Array {
  const acc = new Float32Array(pos.length);
  const s = flip ? -1 : 1;
  for (let row = 0; row + 1 < h; row++) {
    for (let col = 0; col + 1 < w; col++) {
      const i00 = row * w + col, i10 = i00 + 1, i01 = i00 + w, i11 = i01 + 1;
      const t1 = valid[i00] & valid[i01] & valid[i10], t2 = valid[i10] & valid[i01] & valid[i11];
      if ((t1 | t2) === 0) continue;
      const p00 = 3 * i00, p10 = 3 * i10, p01 = 3 * i01, p11 = 3 * i11;
      // The diagonal d = p10 − p01 is an edge of both triangles.
      const dx = pos[p10] - pos[p01], dy = pos[p10 + 1] - pos[p01 + 1], dz = pos[p10 + 2] - pos[p01 + 2];
      let ax = 0, ay = 0, az = 0, bx = 0, by = 0, bz = 0;
      if (t1) {
        // (p01 − p00) × (p10 − p00) = (p01 − p00) × (d + p01 − p00) = (p01 − p00) × d
        const ux = pos[p01] - pos[p00], uy = pos[p01 + 1] - pos[p00 + 1], uz = pos[p01 + 2] - pos[p00 + 2];
        ax = s * (uy * dz - uz * dy); ay = s * (uz * dx - ux * dz); az = s * (ux * dy - uy * dx);
        acc[p00] += ax; acc[p00 + 1] += ay; acc[p00 + 2] += az;
      }
      if (t2) {
        // (p01 − p10) × (p11 − p10) = −d × (p11 − p10)
        const vx = pos[p11] - pos[p10], vy = pos[p11 + 1] - pos[p10 + 1], vz = pos[p11 + 2] - pos[p10 + 2];
        bx = -s * (dy * vz - dz * vy); by = -s * (dz * vx - dx * vz); bz = -s * (dx * vy - dy * vx);
        acc[p11] += bx; acc[p11 + 1] += by; acc[p11 + 2] += bz;
      }
      const sx = ax + bx, sy = ay + by, sz = az + bz;
      acc[p10] += sx; acc[p10 + 1] += sy; acc[p10 + 2] += sz;
      acc[p01] += sx; acc[p01 + 1] += sy; acc[p01 + 2] += sz;
    }
  }
  for (let i = 0; i < acc.length; i += 3) {
    const x = acc[i], y = acc[i + 1], z = acc[i + 2];
    const len = Math.sqrt(x * x + y * y + z * z);
    if (len > 0 && len < Infinity) {
      const k = 1 / len;
      acc[i] = x * k; acc[i + 1] = y * k; acc[i + 2] = z * k;
    } else {
      acc[i] = 0; acc[i + 1] = 1; acc[i + 2] = 0;
    }
  }
  return acc;
}

/** Square tiles of side s = ⌊√tileVertices⌋ vertices that share their border rows and columns. */
function planBlocks(w: number, h: number, tileVertices: number | null): Array<Pick<Block, 'name' | 'tileRow' | 'tileCol' | 'r0' | 'r1' | 'c0' | 'c1'>> {
  if (tileVertices === null) return [{ name: 'terrain', tileRow: null, tileCol: null, r0: 0, r1: h - 1, c0: 0, c1: w - 1 }];
  const step = Math.floor(Math.sqrt(tileVertices)) - 1;
  const out = [];
  for (let tr = 0, r0 = 0; r0 < h - 1; tr++, r0 += step) {
    for (let tc = 0, c0 = 0; c0 < w - 1; tc++, c0 += step) {
      out.push({ name: `tile_r${tr}_c${tc}`, tileRow: tr, tileCol: tc, r0, r1: Math.min(h - 1, r0 + step), c0, c1: Math.min(w - 1, c0 + step) });
    }
  }
  return out;
}

function planBlock(b: ReturnType<typeof planBlocks>[number], pos: Float32Array, valid: Uint8Array, w: number): Block {
  const bw = b.c1 - b.c0 + 1, bh = b.r1 - b.r0 + 1;
  const remap = new Int32Array(bw * bh);
  let triangles = 0;
  for (let r = 0; r + 1 < bh; r++) {
    for (let c = 0; c + 1 < bw; c++) {
      const i00 = (b.r0 + r) * w + b.c0 + c, i10 = i00 + 1, i01 = i00 + w, i11 = i01 + 1;
      const l00 = r * bw + c, l10 = l00 + 1, l01 = l00 + bw, l11 = l01 + 1;
      if (valid[i00] & valid[i01] & valid[i10]) { triangles++; remap[l00] = remap[l01] = remap[l10] = 1; }
      if (valid[i10] & valid[i01] & valid[i11]) { triangles++; remap[l10] = remap[l01] = remap[l11] = 1; }
    }
  }
  let vertices = 0;
  const min: [number, number, number] = [Infinity, Infinity, Infinity];
  const max: [number, number, number] = [-Infinity, -Infinity, -Infinity];
  for (let r = 0, l = 0; r < bh; r++) {
    for (let c = 0; c < bw; c++, l++) {
      if (remap[l] === 0) continue;
      remap[l] = ++vertices;
      const p = 3 * ((b.r0 + r) * w + b.c0 + c);
      for (let k = 0; k < 3; k++) {
        const v = pos[p + k];
        if (v < min[k]) min[k] = v;
        if (v > max[k]) max[k] = v;
      }
    }
  }
  return { ...b, remap, vertices, triangles, min, max };
}

interface BlockViews { position: number; normal: number; uv: number; indices: number }

function writeBlock(b: Block, pos: Float32Array, nrm: Float32Array, valid: Uint8Array, w: number, h: number, flip: boolean,
  out: Uint8Array, binStart: number, v: BlockViews, index16: boolean): void {
  const V = b.vertices;
  const P = new Float32Array(out.buffer, binStart + v.position, 3 * V);
  const N = new Float32Array(out.buffer, binStart + v.normal, 3 * V);
  const T = new Float32Array(out.buffer, binStart + v.uv, 2 * V);
  const bw = b.c1 - b.c0 + 1, bh = b.r1 - b.r0 + 1;
  const remap = b.remap;
  // Used vertices of a block row that are adjacent in the grid are adjacent in the compacted arrays too (indices are
  // assigned row-major), so positions and normals are copied run by run.
  for (let r = 0; r < bh; r++) {
    const row = b.r0 + r;
    for (let c = 0; c < bw;) {
      const l = r * bw + c;
      if (remap[l] === 0) { c++; continue; }
      let e = c + 1;
      while (e < bw && remap[r * bw + e] !== 0) e++;
      const k0 = remap[l] - 1, g0 = row * w + b.c0 + c, g1 = row * w + b.c0 + e;
      P.set(pos.subarray(3 * g0, 3 * g1), 3 * k0);
      N.set(nrm.subarray(3 * g0, 3 * g1), 3 * k0);
      // The cell centre in an image covering the DEM's extent: the image's edges are the grid's outer cell edges.
      const v = (row + 0.5) / h;
      for (let col = b.c0 + c, k = 2 * k0; col < b.c0 + e; col++, k += 2) { T[k] = (col + 0.5) / w; T[k + 1] = v; }
      c = e;
    }
  }
  const I = index16
    ? new Uint16Array(out.buffer, binStart + v.indices, 3 * b.triangles)
    : new Uint32Array(out.buffer, binStart + v.indices, 3 * b.triangles);
  let t = 0;
  for (let r = 0; r + 1 < bh; r++) {
    for (let c = 0; c + 1 < bw; c++) {
      const l00 = r * bw + c, l10 = l00 + 1, l01 = l00 + bw, l11 = l01 + 1;
      const m00 = remap[l00] - 1, m10 = remap[l10] - 1, m01 = remap[l01] - 1, m11 = remap[l11] - 1;
      const i00 = (b.r0 + r) * w + b.c0 + c, i10 = i00 + 1, i01 = i00 + w, i11 = i01 + 1;
      if (valid[i00] & valid[i01] & valid[i10]) {
        if (flip) { I[t++] = m00; I[t++] = m10; I[t++] = m01; } else { I[t++] = m00; I[t++] = m01; I[t++] = m10; }
      }
      if (valid[i10] & valid[i01] & valid[i11]) {
        if (flip) { I[t++] = m10; I[t++] = m11; I[t++] = m01; } else { I[t++] = m10; I[t++] = m01; I[t++] = m11; }
      }
    }
  }
  if (t !== 3 * b.triangles) throw new Error(`GLB writer: block ${b.name} wrote ${t / 3} of ${b.triangles} triangles.`);
}

interface JsonPlan {
  doc: Record<string, unknown>;
  binLength: number;
  views: BlockViews[];
  imageOffset: number;
}

function buildJson(input: GlbInput, blocks: Block[], index16: boolean, a: readonly number[]): JsonPlan {
  const { dem, modelSpace: ms } = input;
  const bufferViews: Array<Record<string, unknown>> = [];
  const accessors: Array<Record<string, unknown>> = [];
  const meshes: Array<Record<string, unknown>> = [];
  const nodes: Array<Record<string, unknown>> = [];
  const views: BlockViews[] = [];
  let offset = 0;
  const view = (byteLength: number, target: number | null): number => {
    const at = offset;
    bufferViews.push(target === null ? { buffer: 0, byteOffset: at, byteLength } : { buffer: 0, byteOffset: at, byteLength, target });
    offset = align4(at + byteLength); // every view starts 4-aligned
    return at;
  };
  const tiled = blocks.length > 1 || blocks[0].tileRow !== null;
  for (const b of blocks) {
    const V = b.vertices;
    const base = accessors.length;
    const v: BlockViews = {
      position: view(12 * V, GL.ARRAY_BUFFER),
      normal: view(12 * V, GL.ARRAY_BUFFER),
      uv: view(8 * V, GL.ARRAY_BUFFER),
      indices: view((index16 ? 2 : 4) * 3 * b.triangles, GL.ELEMENT_ARRAY_BUFFER),
    };
    views.push(v);
    const bv = bufferViews.length - 4;
    accessors.push(
      { bufferView: bv, componentType: GL.FLOAT, count: V, type: 'VEC3', min: b.min, max: b.max },
      { bufferView: bv + 1, componentType: GL.FLOAT, count: V, type: 'VEC3' },
      { bufferView: bv + 2, componentType: GL.FLOAT, count: V, type: 'VEC2' },
      { bufferView: bv + 3, componentType: index16 ? GL.UNSIGNED_SHORT : GL.UNSIGNED_INT, count: 3 * b.triangles, type: 'SCALAR' },
    );
    const mesh: Record<string, unknown> = {
      name: b.name,
      primitives: [{ attributes: { POSITION: base, NORMAL: base + 1, TEXCOORD_0: base + 2 }, indices: base + 3, material: 0, mode: GL.TRIANGLES }],
    };
    if (b.tileRow !== null) {
      mesh.extras = { tileRow: b.tileRow, tileCol: b.tileCol, gridRows: [b.r0, b.r1], gridCols: [b.c0, b.c1] };
    }
    meshes.push(mesh);
  }

  let imageOffset = 0;
  const doc: Record<string, unknown> = {};
  const material: Record<string, unknown> = {
    name: 'terrain',
    pbrMetallicRoughness: { baseColorFactor: [0.8, 0.8, 0.8, 1], metallicFactor: 0, roughnessFactor: 1 },
    doubleSided: false,
  };
  if (input.texture) {
    imageOffset = view(input.texture.bytes.length, null);
    doc.images = [{ bufferView: bufferViews.length - 1, mimeType: input.texture.mimeType }];
    doc.samplers = [{ magFilter: GL.LINEAR, minFilter: GL.LINEAR_MIPMAP_LINEAR, wrapS: GL.CLAMP_TO_EDGE, wrapT: GL.CLAMP_TO_EDGE }];
    doc.textures = [{ sampler: 0, source: 0 }];
    material.pbrMetallicRoughness = { baseColorTexture: { index: 0 }, metallicFactor: 0, roughnessFactor: 1 };
  }

  if (tiled) {
    nodes.push({ name: 'terrain', children: meshes.map((_, k) => k + 1) });
    meshes.forEach((m, k) => nodes.push({ name: m.name, mesh: k }));
  } else {
    nodes.push({ name: 'terrain', mesh: 0 });
  }

  const g = dem.georef;
  const extras = {
    generator: 'Berann',
    ...input.extras,
    crs: { epsg: g.epsg, wkt: g.wkt },
    origin: { crs: [ms.origin[0], ms.origin[1]], elevation: 0 },
    modelSpace: { kind: ms.kind, origin: [ms.origin[0], ms.origin[1]], scale: [ms.scale[0], ms.scale[1]] },
    axes: GLB_AXES,
    grid: { width: dem.width, height: dem.height, geotransform: g.transform, modelTransform: [...a] },
    texcoord: GLB_TEXCOORD,
  };
  Object.assign(doc, {
    asset: { version: '2.0', generator: 'Berann', extras },
    scene: 0,
    scenes: [{ name: dem.name, nodes: [0] }],
    nodes,
    meshes,
    materials: [material],
    accessors,
    bufferViews,
    buffers: [{ byteLength: offset }],
  });
  return { doc, binLength: offset, views, imageOffset };
}

/** The validator (and every viewer) rejects an image whose bytes are not what its mimeType says. */
function checkTexture(t: NonNullable<GlbInput['texture']>): void {
  const b = t.bytes;
  const png = b.length > 8 && b[0] === 0x89 && b[1] === 0x50 && b[2] === 0x4e && b[3] === 0x47;
  const jpeg = b.length > 3 && b[0] === 0xff && b[1] === 0xd8 && b[2] === 0xff;
  if (t.mimeType === 'image/png' && !png) throw new DemError(`The texture is not a PNG image${jpeg ? ' (it is a JPEG)' : ''}.`);
  if (t.mimeType === 'image/jpeg' && !jpeg) throw new DemError(`The texture is not a JPEG image${png ? ' (it is a PNG)' : ''}.`);
}

function align4(x: number): number {
  return Math.ceil(x / 4) * 4;
}
