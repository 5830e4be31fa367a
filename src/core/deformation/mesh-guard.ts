/**
 * The mesh guard (docs/deformation.md §7, on the mesh), the last resort of the fold repair (fold-repair.ts) and its
 * test of which triangles are too thin. A move of the mesh's vertices is scaled per vertex by λ ∈ [0, 1], the largest
 * value that keeps every triangle around the vertex at GUARD_MIN_AREA of its undeformed area or more, whatever its
 * neighbours' λ are. Since every triangle starts positive and no guarded move can make one smaller than that, a mesh
 * moved only by guarded moves cannot fold; λ = 1 wherever the move leaves the triangles alone.
 *
 * Why "whatever its neighbours' λ are": the signed area of a triangle whose vertices move by λa·ua, λb·ub, λc·uc is
 * multilinear in (λa, λb, λc) (each term pairs two different vertices), so on the box [0, s]³ it is smallest at a
 * corner, where each vertex either moves by s·u or stays. A triangle's bound s_T is the largest s for which all eight
 * corners keep the area; a vertex takes the least s_T of its six triangles, so each triangle's λs lie in its own box.
 */

/** The least area (a share of a triangle's undeformed area) a guarded move leaves a triangle. Well above what float32
 *  rounding of the displacements can flip (about 10⁻⁵ of a cell for displacements of kilometres). */
export const GUARD_MIN_AREA = 1e-3;

/** Guarded moves after the last step, each towards the steps' result: a vertex held back by a neighbour that has since
 *  moved on catches up. */
export const GUARD_CATCH_UP = 8;

/** The first s > 0 with c0 + b·s + c·s² = 0 (c0 > 0), or Infinity. */
function firstRoot(c0: number, b: number, c: number): number {
  const disc = b * b - 4 * c * c0;
  if (disc < 0) return Infinity;
  const den = Math.sqrt(disc) - b;
  return den > 0 ? (2 * c0) / den : Infinity;
}

/**
 * s_T of one triangle (a, b, c), oriented so that o·(e1 × e2) > 0 undeformed: e1 = b − a, e2 = c − a where the
 * vertices are now, u* their proposed moves, `floor` the least area. The area with the vertices of S ⊆ {a, b, c} moved
 * by s·u is A + s·Σ_{i∈S} βi + s²·Σ_{i<j∈S} γij.
 */
export function triangleBound(e1x: number, e1y: number, e2x: number, e2y: number, uax: number, uay: number,
  ubx: number, uby: number, ucx: number, ucy: number, o: number, floor: number): number {
  const A = o * (e1x * e2y - e1y * e2x);
  if (!(A > floor)) return 0;
  const c0 = A - floor;
  const ba = -o * ((e1x * uay - e1y * uax) + (uax * e2y - uay * e2x));
  const bb = o * (ubx * e2y - uby * e2x);
  const bc = o * (e1x * ucy - e1y * ucx);
  const gab = -o * (ubx * uay - uby * uax);
  const gac = -o * (uax * ucy - uay * ucx);
  const gbc = o * (ubx * ucy - uby * ucx);
  return Math.min(1, firstRoot(c0, ba, 0), firstRoot(c0, bb, 0), firstRoot(c0, bc, 0),
    firstRoot(c0, ba + bb, gab), firstRoot(c0, ba + bc, gac), firstRoot(c0, bb + bc, gbc),
    firstRoot(c0, ba + bb + bc, gab + gac + gbc));
}

/**
 * λ per vertex of a W × H grid (row-major) for one move: (ax, ay) are the displacements so far, (ux, uy) the move
 * proposed, `z` NaN where there is no vertex, `t` the grid's transform (its column and row steps: t[1], t[4] and
 * t[2], t[5]). The two triangles of a cell are the terrain mesh's and detectFoldOver's: (c,r)(c,r+1)(c+1,r) and
 * (c,r+1)(c+1,r+1)(c+1,r). A triangle with a missing vertex does not bind.
 */
export function guardMove(W: number, H: number, t: ArrayLike<number>, z: ArrayLike<number>,
  ax: ArrayLike<number>, ay: ArrayLike<number>, ux: ArrayLike<number>, uy: ArrayLike<number>, lambda: Float64Array): void {
  lambda.fill(1, 0, W * H);
  const o = Math.sign(t[2] * t[4] - t[5] * t[1]);
  const floor = GUARD_MIN_AREA * Math.abs(t[1] * t[5] - t[2] * t[4]); // in units of e1 × e2, twice the area
  for (let r = 0; r + 1 < H; r++) {
    for (let c = 0; c + 1 < W; c++) {
      const i00 = r * W + c, i10 = i00 + 1, i01 = i00 + W, i11 = i01 + 1;
      const v00 = z[i00] === z[i00], v10 = z[i10] === z[i10], v01 = z[i01] === z[i01], v11 = z[i11] === z[i11];
      if (v00 && v01 && v10) {
        // Triangle 1: a = 00, b = 01, c = 10.
        const s = triangleBound(t[2] + ax[i01] - ax[i00], t[5] + ay[i01] - ay[i00], t[1] + ax[i10] - ax[i00], t[4] + ay[i10] - ay[i00],
          ux[i00], uy[i00], ux[i01], uy[i01], ux[i10], uy[i10], o, floor);
        if (s < 1) {
          if (s < lambda[i00]) lambda[i00] = s;
          if (s < lambda[i01]) lambda[i01] = s;
          if (s < lambda[i10]) lambda[i10] = s;
        }
      }
      if (v01 && v11 && v10) {
        // Triangle 2: a = 01, b = 11, c = 10.
        const s = triangleBound(t[1] + ax[i11] - ax[i01], t[4] + ay[i11] - ay[i01],
          t[1] - t[2] + ax[i10] - ax[i01], t[4] - t[5] + ay[i10] - ay[i01],
          ux[i01], uy[i01], ux[i11], uy[i11], ux[i10], uy[i10], o, floor);
        if (s < 1) {
          if (s < lambda[i01]) lambda[i01] = s;
          if (s < lambda[i11]) lambda[i11] = s;
          if (s < lambda[i10]) lambda[i10] = s;
        }
      }
    }
  }
}
