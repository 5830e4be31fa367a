/**
 * Void filling: NaN holes (SRTM voids, nodata) get smooth elevations so that the terrain mesh does not tear.
 *
 * Which voids: by default only the INTERIOR ones, the void regions enclosed by data. A void region is a connected
 * component of NaN cells, 8-connected (cells that touch at a corner belong together), so a region that does not
 * reach the raster's border is enclosed by a 4-connected ring of data cells. Regions that reach the border (the
 * nodata collar a reprojected DEM has, the sea outside a coastline) are left NaN: filling them would invent terrain
 * that no data constrains, so they stay holes in the app and the GLB and nodata in the GeoTIFFs. 'all' fills every
 * void, the border ones included (`berann export --fill-voids`, the app's "Fill voids at the edges too").
 *
 * Push–pull: a pyramid of 2×2 averages of the valid cells is built (pull), then every void takes the bilinear
 * interpolation of the next coarser level, coarsest first (push). That gives each hole a plausible surface from its
 * surroundings in O(n). A few Gauss–Seidel sweeps of the Laplace equation, over the filled cells only, then remove
 * the remaining pyramid creases; each update is an average of neighbours, so values stay within the range around.
 */
import type { Dem } from './dem';
import { pyramidLevel } from './pyramid';

const RELAXATION_SWEEPS = 48;

/** Which voids to fill: 'interior' (the default) those enclosed by data, 'all' every one. */
export type VoidFill = 'interior' | 'all';
export const DEFAULT_VOID_FILL: VoidFill = 'interior';

const pctText = (k: number, n: number) => {
  const pct = (100 * k) / n;
  return pct < 0.1 ? pct.toFixed(2) : pct.toFixed(1);
};

/**
 * Fills NaN holes smoothly in place: the interior ones, or all of them with `which = 'all'`. Returns the number of
 * cells filled and adds a notice to dem.notices (one for the cells filled, one for border voids left empty).
 * Valid cells never change. A DEM without any valid cell is left as it is.
 */
export function fillVoids(dem: Dem, which: VoidFill = DEFAULT_VOID_FILL): number {
  const { width: w, height: h, elevations: z } = dem;
  const n = w * h;
  let voids = 0;
  for (let i = 0; i < n; i++) if (z[i] !== z[i]) voids++;
  if (voids === 0 || voids === n) return 0;

  const border = which === 'all' ? null : borderVoids(z, w, h);
  let left = 0;
  if (border) for (let i = 0; i < n; i++) left += border[i];
  const count = voids - left;
  if (count > 0) {
    const holes = new Int32Array(count);
    for (let i = 0, k = 0; i < n; i++) if (z[i] !== z[i] && !(border && border[i])) holes[k++] = i;
    pushPull(z, w, h, holes);
    relax(z, w, h, holes);
    dem.notices.push(
      `${count.toLocaleString('en-US')} cells without data (${pctText(count, n)}%) were filled by smooth interpolation from their surroundings.`,
    );
  }
  if (left > 0) {
    dem.notices.push(
      `${left.toLocaleString('en-US')} cells without data (${pctText(left, n)}%) reach the DEM's edge and were left empty.`,
    );
  }
  return count;
}

/** 1 for every NaN cell whose 8-connected void region reaches the raster's border: a flood fill from the border. */
export function borderVoids(z: Float32Array, w: number, h: number): Uint8Array {
  const mark = new Uint8Array(w * h);
  const stack: number[] = [];
  const seed = (i: number) => {
    if (mark[i] === 0 && z[i] !== z[i]) { mark[i] = 1; stack.push(i); }
  };
  for (let c = 0; c < w; c++) { seed(c); seed((h - 1) * w + c); }
  for (let r = 0; r < h; r++) { seed(r * w); seed(r * w + w - 1); }
  while (stack.length > 0) {
    const i = stack.pop()!;
    const r = (i / w) | 0, c = i - r * w;
    const r0 = r > 0 ? r - 1 : r, r1 = r < h - 1 ? r + 1 : r;
    const c0 = c > 0 ? c - 1 : c, c1 = c < w - 1 ? c + 1 : c;
    for (let rr = r0; rr <= r1; rr++) for (let cc = c0; cc <= c1; cc++) seed(rr * w + cc);
  }
  return mark;
}

/**
 * The DEM at pyramid level `level` with its voids filled as `which` says, on a copy (the input DEM and its cached
 * levels never change; a level without voids is returned as it is), and the number of cells filled. The app's preview and every export (app and CLI, through
 * src/core/pipeline.ts) prepare their grid with this one function, so the terrain shown is the terrain exported.
 */
export function filledLevel(dem: Dem, level: number, which: VoidFill = DEFAULT_VOID_FILL): { dem: Dem; filled: number } {
  const d = pyramidLevel(dem, level);
  let any = false;
  for (let i = 0; i < d.elevations.length && !any; i++) any = d.elevations[i] !== d.elevations[i];
  if (!any) return { dem: d, filled: 0 };
  const copy: Dem = { ...d, elevations: d.elevations.slice(), notices: [...d.notices] };
  const filled = fillVoids(copy, which);
  return { dem: copy, filled };
}

interface Level {
  w: number;
  h: number;
  v: Float32Array;
  /** 1 where the level has a value, 0 where it is still void. */
  m: Uint8Array;
}

function pushPull(z: Float32Array, w: number, h: number, holes: Int32Array): void {
  // Every void is excluded from the averages (border voids that stay NaN included); only `holes` are written.
  const base: Level = { w, h, v: z, m: new Uint8Array(w * h) };
  for (let i = 0; i < w * h; i++) base.m[i] = z[i] === z[i] ? 1 : 0;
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
