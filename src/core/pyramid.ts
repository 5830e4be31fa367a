/**
 * The Gaussian pyramid of a DEM: coarser levels for interactive editing of big DEMs. Level 0 is the DEM itself;
 * level ℓ + 1 has floor(w/2) × floor(h/2) cells, each the NaN-aware area average of the finer level over its
 * footprint. The footprint grid is centred on the same extent centre, so model space (origin = extent centre, see
 * model-space.ts) is the same at every level and handles in model space or CRS coordinates apply unchanged.
 *
 * Per axis: an even count n pairs fine cells (2i, 2i+1) with weights ½, ½ (the extent is unchanged); an odd count
 * drops half a fine cell at each end, so coarse cell i covers fine cells 2i, 2i+1, 2i+2 with weights ¼, ½, ¼ (a
 * binomial prefilter, and still the exact area average of the footprint). See docs/deformation.md.
 */
import { type Dem, type GeoTransform, DemError } from './dem';

const cache = new WeakMap<Dem, Dem[]>();

/** Weights and first fine index of coarse cell i along an axis of n fine cells. */
function axisTaps(n: number): { taps: number[]; shift: number } {
  return n % 2 === 0 ? { taps: [0.5, 0.5], shift: 0 } : { taps: [0.25, 0.5, 0.25], shift: 0.5 };
}

/** One halving step. */
function halve(dem: Dem): Dem {
  const { width: w, height: h } = dem;
  const W = Math.floor(w / 2), H = Math.floor(h / 2);
  if (W < 1 || H < 1) throw new DemError(`${dem.name}: a ${w} × ${h} grid cannot be halved further.`);
  const ax = axisTaps(w), ay = axisTaps(h);
  const src = dem.elevations;
  // Separable: rows first into a temporary (value and weight sums kept apart, so NaN cells simply drop out).
  const tv = new Float64Array(W * h), tw = new Float64Array(W * h);
  for (let r = 0; r < h; r++) {
    for (let i = 0; i < W; i++) {
      let s = 0, sw = 0;
      for (let k = 0; k < ax.taps.length; k++) {
        const z = src[r * w + 2 * i + k];
        if (z === z) { s += ax.taps[k] * z; sw += ax.taps[k]; }
      }
      tv[r * W + i] = s; tw[r * W + i] = sw;
    }
  }
  const out = new Float32Array(W * H);
  for (let j = 0; j < H; j++) {
    for (let i = 0; i < W; i++) {
      let s = 0, sw = 0;
      for (let k = 0; k < ay.taps.length; k++) {
        const idx = (2 * j + k) * W + i;
        s += ay.taps[k] * tv[idx]; sw += ay.taps[k] * tw[idx];
      }
      out[j * W + i] = sw > 0 ? s / sw : NaN;
    }
  }
  const t = dem.georef.transform;
  const ox = ax.shift, oy = ay.shift;
  const transform: GeoTransform = [
    t[0] + ox * t[1] + oy * t[2], 2 * t[1], 2 * t[2],
    t[3] + ox * t[4] + oy * t[5], 2 * t[4], 2 * t[5],
  ];
  return {
    ...dem,
    width: W,
    height: H,
    elevations: out,
    georef: { ...dem.georef, transform },
    dtype: 'float32',
    notices: [...dem.notices],
  };
}

/** The DEM at pyramid level `level` (0 = the DEM itself). Levels are computed once per DEM and cached. */
export function pyramidLevel(dem: Dem, level: number): Dem {
  if (!Number.isInteger(level) || level < 0) throw new DemError(`Pyramid level ${level} is not a whole number ≥ 0.`);
  if (level === 0) return dem;
  let levels = cache.get(dem);
  if (!levels) { levels = [dem]; cache.set(dem, levels); }
  while (levels.length <= level) {
    const last = levels[levels.length - 1];
    if (last.width < 2 || last.height < 2) {
      throw new DemError(`${dem.name}: pyramid level ${level} does not exist (level ${levels.length - 1} is ${last.width} × ${last.height}).`);
    }
    levels.push(halve(last));
  }
  return levels[level];
}

/** Size of level ℓ without computing it. */
export function levelSize(dem: Pick<Dem, 'width' | 'height'>, level: number): { width: number; height: number } {
  let w = dem.width, h = dem.height;
  for (let l = 0; l < level; l++) { w = Math.floor(w / 2); h = Math.floor(h / 2); }
  return { width: w, height: h };
}

/** Number of levels (≥ 1): level 0 plus every halving whose result still has at least minSize cells on each side. */
export function levelCount(dem: Pick<Dem, 'width' | 'height'>, minSize = 64): number {
  let w = dem.width, h = dem.height, n = 1;
  while (Math.floor(w / 2) >= minSize && Math.floor(h / 2) >= minSize) { w = Math.floor(w / 2); h = Math.floor(h / 2); n++; }
  return n;
}

/** The finest level with at most maxVertices vertices (one vertex per cell); the coarsest possible if none is. */
export function levelForBudget(dem: Pick<Dem, 'width' | 'height'>, maxVertices: number): number {
  let w = dem.width, h = dem.height, level = 0;
  while (w * h > maxVertices && w >= 2 && h >= 2) { w = Math.floor(w / 2); h = Math.floor(h / 2); level++; }
  return level;
}
