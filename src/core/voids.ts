/**
 * Void filling: NaN holes (SRTM voids, nodata) get smooth elevations so that the terrain mesh does not tear.
 *
 * Push–pull: a pyramid of 2×2 averages of the valid cells is built (pull), then every void takes the bilinear
 * interpolation of the next coarser level, coarsest first (push). That gives each hole a plausible surface from its
 * surroundings in O(n). A few Gauss–Seidel sweeps of the Laplace equation, over the filled cells only, then remove
 * the remaining pyramid creases; each update is an average of neighbours, so values stay within the range around.
 */
import type { Dem } from './dem';

const RELAXATION_SWEEPS = 48;

/** Fills NaN holes smoothly in place; returns the number of cells filled and adds a notice to dem.notices. */
export function fillVoids(dem: Dem): number {
  const { width: w, height: h, elevations: z } = dem;
  const n = w * h;
  let voids = 0;
  for (let i = 0; i < n; i++) if (z[i] !== z[i]) voids++;
  if (voids === 0 || voids === n) return 0;

  const holes = new Int32Array(voids);
  for (let i = 0, k = 0; i < n; i++) if (z[i] !== z[i]) holes[k++] = i;

  pushPull(z, w, h, holes);
  relax(z, w, h, holes);

  const pct = (100 * voids) / n;
  dem.notices.push(
    `${voids.toLocaleString('en-US')} cells without data (${pct < 0.1 ? pct.toFixed(2) : pct.toFixed(1)}%) were filled by smooth interpolation from their surroundings.`,
  );
  return voids;
}

interface Level {
  w: number;
  h: number;
  v: Float32Array;
  /** 1 where the level has a value, 0 where it is still void. */
  m: Uint8Array;
}

function pushPull(z: Float32Array, w: number, h: number, holes: Int32Array): void {
  const base: Level = { w, h, v: z, m: new Uint8Array(w * h).fill(1) };
  for (let k = 0; k < holes.length; k++) base.m[holes[k]] = 0;
  const levels: Level[] = [base];
  // Pull: average the valid cells of each 2×2 block, until a level has no void left.
  for (let L = base; (L === base || hasVoid(L)) && (L.w > 1 || L.h > 1); ) {
    const cw = (L.w + 1) >> 1, ch = (L.h + 1) >> 1;
    const v = new Float32Array(cw * ch), m = new Uint8Array(cw * ch);
    for (let r = 0; r < ch; r++) {
      const r0 = 2 * r, r1 = Math.min(2 * r + 1, L.h - 1);
      for (let c = 0; c < cw; c++) {
        const c0 = 2 * c, c1 = Math.min(2 * c + 1, L.w - 1);
        let s = 0, k = 0;
        const a = r0 * L.w + c0, b = r0 * L.w + c1, d = r1 * L.w + c0, e = r1 * L.w + c1;
        if (L.m[a]) { s += L.v[a]; k++; }
        if (c1 !== c0 && L.m[b]) { s += L.v[b]; k++; }
        if (r1 !== r0) {
          if (L.m[d]) { s += L.v[d]; k++; }
          if (c1 !== c0 && L.m[e]) { s += L.v[e]; k++; }
        }
        if (k > 0) {
          v[r * cw + c] = s / k;
          m[r * cw + c] = 1;
        }
      }
    }
    L = { w: cw, h: ch, v, m };
    levels.push(L);
  }
  // Push: coarsest first, each void takes the bilinear interpolation of the (by then complete) coarser level.
  for (let li = levels.length - 2; li >= 1; li--) pushLevel(levels[li], levels[li + 1]);
  // The finest level: only its holes need visiting.
  if (levels.length > 1) {
    const C = levels[1];
    for (let k = 0; k < holes.length; k++) {
      const i = holes[k], r = (i / w) | 0, c = i - r * w;
      z[i] = bilinear(C, (r + 0.5) / 2 - 0.5, (c + 0.5) / 2 - 0.5);
    }
  }
}

function bilinear(C: Level, y: number, x: number): number {
  const cy = Math.min(Math.max(y, 0), C.h - 1), cx = Math.min(Math.max(x, 0), C.w - 1);
  const y0 = Math.floor(cy), y1 = Math.min(y0 + 1, C.h - 1), fy = cy - y0;
  const x0 = Math.floor(cx), x1 = Math.min(x0 + 1, C.w - 1), fx = cx - x0;
  const top = C.v[y0 * C.w + x0] * (1 - fx) + C.v[y0 * C.w + x1] * fx;
  const bottom = C.v[y1 * C.w + x0] * (1 - fx) + C.v[y1 * C.w + x1] * fx;
  return top * (1 - fy) + bottom * fy;
}

/** Fills the voids of level F from the complete coarser level C. */
function pushLevel(F: Level, C: Level): void {
  for (let r = 0; r < F.h; r++) {
    // Fine cell centre r maps to coarse coordinate (r + 0.5)/2 − 0.5.
    const cy = Math.min(Math.max((r + 0.5) / 2 - 0.5, 0), C.h - 1);
    const y0 = Math.floor(cy), y1 = Math.min(y0 + 1, C.h - 1), fy = cy - y0;
    for (let c = 0; c < F.w; c++) {
      const i = r * F.w + c;
      if (F.m[i]) continue;
      const cx = Math.min(Math.max((c + 0.5) / 2 - 0.5, 0), C.w - 1);
      const x0 = Math.floor(cx), x1 = Math.min(x0 + 1, C.w - 1), fx = cx - x0;
      const top = C.v[y0 * C.w + x0] * (1 - fx) + C.v[y0 * C.w + x1] * fx;
      const bottom = C.v[y1 * C.w + x0] * (1 - fx) + C.v[y1 * C.w + x1] * fx;
      F.v[i] = top * (1 - fy) + bottom * fy;
      F.m[i] = 1;
    }
  }
}

function hasVoid(L: Level): boolean {
  for (let i = 0; i < L.m.length; i++) if (L.m[i] === 0) return true;
  return false;
}

/** Gauss–Seidel sweeps of ∇²z = 0 over the filled cells, the valid cells held fixed as boundary values. */
function relax(z: Float32Array, w: number, h: number, holes: Int32Array): void {
  // Interior holes take the plain 4-neighbour mean; the few on the raster's edge average the neighbours they have.
  let nInner = 0;
  for (let k = 0; k < holes.length; k++) {
    const i = holes[k], r = (i / w) | 0, c = i - r * w;
    if (r > 0 && r < h - 1 && c > 0 && c < w - 1) nInner++;
  }
  const inner = new Int32Array(nInner), edge = new Int32Array(holes.length - nInner);
  for (let k = 0, a = 0, b = 0; k < holes.length; k++) {
    const i = holes[k], r = (i / w) | 0, c = i - r * w;
    if (r > 0 && r < h - 1 && c > 0 && c < w - 1) inner[a++] = i;
    else edge[b++] = i;
  }
  for (let sweep = 0; sweep < RELAXATION_SWEEPS; sweep++) {
    for (let k = 0; k < inner.length; k++) {
      const i = inner[k];
      z[i] = 0.25 * (z[i - 1] + z[i + 1] + z[i - w] + z[i + w]);
    }
    for (let k = 0; k < edge.length; k++) {
      const i = edge[k];
      const r = (i / w) | 0, c = i - r * w;
      let s = 0, m = 0;
      if (c > 0) { s += z[i - 1]; m++; }
      if (c < w - 1) { s += z[i + 1]; m++; }
      if (r > 0) { s += z[i - w]; m++; }
      if (r < h - 1) { s += z[i + w]; m++; }
      if (m > 0) z[i] = s / m;
    }
  }
}
