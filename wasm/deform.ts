// The fast deformation kernel (AssemblyScript → WASM SIMD). It implements docs/deformation.md in float32, f32x4,
// for grids whose rows are axis-aligned in model space (y constant along a row). The JS wrapper
// (src/core/deformation/kernel.ts) lays out memory, sets the pointers below and post-processes the candidates for
// coincidence with the float64 reference, so this file only does the bulk arithmetic.
//
// Precision: float32 sees only small, accurate offsets. Handle x is re-centred in float64 on each block of 16 grid
// points, handle y on each row (rows are axis-aligned), and handle z is split hi + lo so that
// (hi − elevation) is exact near the handle (Sterbenz) and lo restores the rest.

// ---- memory layout, set by the wrapper ----------------------------------------------------------------------------
// REC: one 48-byte record per handle, nA of them, non-vertical first, so that the inner loops walk one pointer and
// read every field at a constant offset:
//   0 hx f64 · 8 sy² f32 (per row) · 12 pz hi · 16 pz lo (pz = hi + lo to ~1e-11 m) · 20 δx · 24 δy · 28 δz (δ = q − p)
//   32 sx f32 (per block) · 36 sy f32 (per row) · 40 hy f64
// TAB: 16-byte records [cx, cy, c·(c + δ), c×δ] per horizontal handle, c = p − o about the block origin o (MLS).
const REC_SIZE: usize = 48;
const TAB_SIZE: usize = 16;
let REC: usize = 0; let TAB: usize = 0; let TABS: usize = 0; let TABLES: bool = false;
let OXR: f32 = 0; let OYR: f32 = 0; // o relative to the block centre
let RI: usize = 0; let RK: usize = 0; let RS: usize = 0; // radial handles: i32 index, f32 strength, f32 1/r²
let TMP: usize = 0;                                      // 16 f32 for the last, partial vector of a row
let WB: usize = 0; // MLS scratch: the 2D squared distances of the horizontal pass for the vertical one, 32 B per handle
let nH: i32 = 0; let nA: i32 = 0; let nR: i32 = 0;
// Shifted evaluation (the fold-free steps, docs/deformation.md §7): each grid point is evaluated at its position plus
// (SX[i], SY[i]) (f32 per point, laid out like Z); 0 = none.
let SX: usize = 0; let SY: usize = 0;

export function setShift(sx: usize, sy: usize): void { SX = sx; SY = sy; }

// tabs: nH² TAB records (nH per origin handle) when tables is set, else scratch for nH of them.
export function setLayout(rec: usize, tabs: usize, tables: bool, ri: usize, rk: usize, rs: usize, tmp: usize,
  wb: usize, nh: i32, na: i32, nr: i32): void {
  REC = rec; TABS = tabs; TAB = tabs; TABLES = tables; RI = ri; RK = rk; RS = rs; TMP = tmp; WB = wb;
  nH = nh; nA = na; nR = nr;
}

// ---- weights ------------------------------------------------------------------------------------------------------
// Weight parameters of one component (horizontal or vertical). Modes: 0 = 1/d², 1 = (1/d − 1/R)₊², 2 = (d/L)^−e,
// 3 = (L/d − L/R)₊^e. Modes 2 and 3 are normalised by a length L (the wrapper scales the counterweight and the
// coincidence threshold alike) so that float32 exp/log stay in range for any exponent.
let hInvR: f32 = 0; let hE: f32 = 2; let hLogL2: f32 = 0; let hL: f32 = 1; let hLInvR: f32 = 0;
let hCw: f32 = 0; let hThr: f32 = 0;
let zInvR: f32 = 0; let zE: f32 = 2; let zLogL2: f32 = 0; let zL: f32 = 1; let zLInvR: f32 = 0;
let zCw: f32 = 0; let zThr: f32 = 0;

export function setWeights(hinvR: f32, he: f32, hlogL2: f32, hl: f32, hlinvR: f32, hcw: f32, hthr: f32,
  zinvR: f32, ze: f32, zlogL2: f32, zl: f32, zlinvR: f32, zcw: f32, zthr: f32): void {
  hInvR = hinvR; hE = he; hLogL2 = hlogL2; hL = hl; hLInvR = hlinvR; hCw = hcw; hThr = hthr;
  zInvR = zinvR; zE = ze; zLogL2 = zlogL2; zL = zl; zLInvR = zlinvR; zCw = zcw; zThr = zthr;
}

const LOG2_C1: f32 = 2.8853900817779268; // 2/ln 2
const LOG2_C3: f32 = 0.9617966939259756; // 2/(3 ln 2)
const LOG2_C5: f32 = 0.5770780163555854;
const LOG2_C7: f32 = 0.4121985831111324;
const LOG2_C9: f32 = 0.3205988979753252;

// log₂ x for x > 0: exponent + atanh series of the mantissa reduced to [√½, √2] (error < 1e-8 relative).
@inline function log2v(x: v128): v128 {
  let e = i32x4.sub(i32x4.shr_u(x, 23), i32x4.splat(127));
  let m = v128.or(v128.and(x, i32x4.splat(0x007fffff)), i32x4.splat(0x3f800000));
  const big = f32x4.gt(m, f32x4.splat(1.4142135623730951));
  m = v128.bitselect(f32x4.mul(m, f32x4.splat(0.5)), m, big);
  e = i32x4.sub(e, big);
  const one = f32x4.splat(1);
  const t = f32x4.div(f32x4.sub(m, one), f32x4.add(m, one));
  const t2 = f32x4.mul(t, t);
  let p = f32x4.add(f32x4.splat(LOG2_C7), f32x4.mul(t2, f32x4.splat(LOG2_C9)));
  p = f32x4.add(f32x4.splat(LOG2_C5), f32x4.mul(t2, p));
  p = f32x4.add(f32x4.splat(LOG2_C3), f32x4.mul(t2, p));
  p = f32x4.add(f32x4.splat(LOG2_C1), f32x4.mul(t2, p));
  return f32x4.add(f32x4.convert_i32x4_s(e), f32x4.mul(t, p));
}

// 2^y, y clamped to [−126, 126] (so weights stay finite and normal), degree-7 Taylor on [−½, ½] (error < 1e-8).
@inline function exp2v(y0: v128): v128 {
  const y = f32x4.max(f32x4.min(y0, f32x4.splat(126)), f32x4.splat(-126));
  const n = f32x4.nearest(y);
  const f = f32x4.mul(f32x4.sub(y, n), f32x4.splat(0.6931471805599453)); // f·ln 2 ∈ [−0.35, 0.35]
  let p = f32x4.add(f32x4.splat(1.0 / 720.0), f32x4.mul(f, f32x4.splat(1.0 / 5040.0)));
  p = f32x4.add(f32x4.splat(1.0 / 120.0), f32x4.mul(f, p));
  p = f32x4.add(f32x4.splat(1.0 / 24.0), f32x4.mul(f, p));
  p = f32x4.add(f32x4.splat(1.0 / 6.0), f32x4.mul(f, p));
  p = f32x4.add(f32x4.splat(0.5), f32x4.mul(f, p));
  p = f32x4.add(f32x4.splat(1), f32x4.mul(f, p));
  p = f32x4.add(f32x4.splat(1), f32x4.mul(f, p));
  const scale = i32x4.shl(i32x4.add(i32x4.trunc_sat_f32x4_s(n), i32x4.splat(127)), 23);
  return f32x4.mul(p, scale);
}

// `mode` is a literal at every call site, so after inlining only one branch survives.
@inline function weight(mode: i32, d2: v128, invR: v128, e: v128, logL2: v128, L: v128, LinvR: v128): v128 {
  if (mode == 0) return f32x4.div(f32x4.splat(1), d2);
  if (mode == 1) {
    const t = f32x4.max(f32x4.sub(f32x4.div(f32x4.splat(1), f32x4.sqrt(d2)), invR), f32x4.splat(0));
    return f32x4.mul(t, t);
  }
  if (mode == 2) return exp2v(f32x4.mul(f32x4.mul(e, f32x4.splat(-0.5)), f32x4.sub(log2v(d2), logL2)));
  const t = f32x4.sub(f32x4.div(L, f32x4.sqrt(d2)), LinvR);
  return v128.and(exp2v(f32x4.mul(e, log2v(t))), f32x4.gt(t, f32x4.splat(0)));
}

// ---- per-row and per-block helpers --------------------------------------------------------------------------------
@inline function recentreRow(cy: f64): void {
  for (let p = REC, e = REC + <usize>nA * REC_SIZE; p < e; p += REC_SIZE) {
    const y = load<f64>(p, 40) - cy;
    store<f32>(p, <f32>y, 36);
    store<f32>(p, <f32>(y * y), 8);
  }
}

// MLS: moments about the handle nearest the block. Where one handle dominates the weights (a grid point close to
// it), the weighted centroid is next to it, and moments about it do not cancel in float32. With tables (the wrapper
// precomputed the records for every origin handle: nH² of them), choosing o is a pointer change; otherwise the
// moments are recomputed here. Also re-centres x on the block (sx).
@inline function mlsOrigin(cx: f64, cy: f64): void {
  let best: f64 = Infinity, k = 0, i = 0;
  const eH = REC + <usize>nH * REC_SIZE, eA = REC + <usize>nA * REC_SIZE;
  let p = REC;
  for (; p < eH; p += REC_SIZE, i++) {
    const x = load<f64>(p) - cx;
    store<f32>(p, <f32>x, 32);
    const d2 = x * x + <f64>load<f32>(p, 8);
    if (d2 < best) { best = d2; k = i; }
  }
  for (; p < eA; p += REC_SIZE) store<f32>(p, <f32>(load<f64>(p) - cx), 32);
  const ko = REC + <usize>k * REC_SIZE;
  const ox = load<f64>(ko), oy = load<f64>(ko, 40);
  OXR = <f32>(ox - cx); OYR = <f32>(oy - cy);
  if (TABLES) { TAB = TABS + <usize>k * <usize>nH * TAB_SIZE; return; }
  TAB = TABS;
  let t = TABS;
  for (p = REC; p < eH; p += REC_SIZE, t += TAB_SIZE) {
    const x = load<f64>(p) - ox, y = load<f64>(p, 40) - oy;
    const dx = <f64>load<f32>(p, 20), dy = <f64>load<f32>(p, 24);
    store<f32>(t, <f32>x, 0);
    store<f32>(t, <f32>y, 4);
    store<f32>(t, <f32>(x * (x + dx) + y * (y + dy)), 8);
    store<f32>(t, <f32>(x * dy - y * dx), 12);
  }
}

// Results of one vector of grid points, passed through globals (this module has no heap).
let RDX: v128 = i32x4(0, 0, 0, 0);
let RDY: v128 = i32x4(0, 0, 0, 0);

// Adds the radial fields (v − c)·k·(1 − u²)₊² to (RDX, RDY) of 4 grid points at lane offsets offx from the block
// centre (the records' sx and sy are relative to it).
@inline function radial(offx: v128): void {
  for (let r = 0; r < nR; r++) {
    const p = REC + <usize>load<i32>(RI + (<usize>r << 2)) * REC_SIZE;
    const ex = f32x4.sub(v128.load32_splat(p, 32), offx);
    const ey = v128.load32_splat(p, 36);
    const u2 = f32x4.mul(f32x4.add(f32x4.mul(ex, ex), f32x4.mul(ey, ey)), v128.load32_splat(RS + (<usize>r << 2)));
    const t = f32x4.max(f32x4.sub(f32x4.splat(1), u2), f32x4.splat(0));
    const f = f32x4.mul(v128.load32_splat(RK + (<usize>r << 2)), f32x4.mul(t, t));
    RDX = f32x4.sub(RDX, f32x4.mul(ex, f)); // v − c = −e
    RDY = f32x4.sub(RDY, f32x4.mul(ey, f));
  }
}

@inline function nanWhere(v: v128, vz: v128): v128 {
  return v128.or(v, f32x4.ne(vz, vz)); // all-ones lanes are NaN
}

let flagCount: i32 = 0;

// Lanes to hand to the reference: a weight sum above the coincidence threshold, or not a number (0·∞ where a grid
// point sits exactly on a handle), on a lane whose elevation is valid.
@inline function candidate(sw: v128, thr: v128, vz: v128): v128 {
  return v128.and(v128.or(f32x4.gt(sw, thr), f32x4.ne(sw, sw)), f32x4.eq(vz, vz));
}

@inline function flagLanes(mask: v128, base: i32, FL: usize, lanes: i32): void {
  if (!v128.any_true(mask)) return;
  if (lanes > 0 && i32x4.extract_lane(mask, 0) != 0) { store<i32>(FL + (<usize>flagCount << 2), base); flagCount++; }
  if (lanes > 1 && i32x4.extract_lane(mask, 1) != 0) { store<i32>(FL + (<usize>flagCount << 2), base + 1); flagCount++; }
  if (lanes > 2 && i32x4.extract_lane(mask, 2) != 0) { store<i32>(FL + (<usize>flagCount << 2), base + 2); flagCount++; }
  if (lanes > 3 && i32x4.extract_lane(mask, 3) != 0) { store<i32>(FL + (<usize>flagCount << 2), base + 3); flagCount++; }
}

// Stores lanes [0, lanes) of v (lanes may be ≤ 0 or > 4: then none or all).
@inline function storeVector(v: v128, out: usize, lanes: i32): void {
  if (lanes >= 4) { v128.store(out, v); return; }
  if (lanes <= 0) return;
  v128.store(TMP, v);
  for (let k = 0; k < lanes; k++) store<f32>(out + (<usize>k << 2), load<f32>(TMP + (<usize>k << 2)));
}

/** Start of the memory the wrapper may lay out (this module allocates nothing itself). */
export function heapBase(): usize { return __heap_base; }

// Squared 3D distance from 4 grid points (x offsets offx from the block centre, elevations vz) to the handle of
// record p: ex² + ez² + ey², with ez = (z hi − elevation) + z lo.
@inline function distance3(p: usize, offx: v128, vz: v128): v128 {
  const ex = f32x4.sub(v128.load32_splat(p, 32), offx);
  const ez = f32x4.add(f32x4.sub(v128.load32_splat(p, 12), vz), v128.load32_splat(p, 16));
  return f32x4.add(f32x4.add(f32x4.mul(ex, ex), f32x4.mul(ez, ez)), v128.load32_splat(p, 8));
}

// distance3 for shifted points: offx includes the points' x shifts, shy their y shifts (the record's sy² is for the
// unshifted row).
@inline function distance3s(p: usize, offx: v128, shy: v128, vz: v128): v128 {
  const ex = f32x4.sub(v128.load32_splat(p, 32), offx), ey = f32x4.sub(v128.load32_splat(p, 36), shy);
  const ez = f32x4.add(f32x4.sub(v128.load32_splat(p, 12), vz), v128.load32_splat(p, 16));
  return f32x4.add(f32x4.add(f32x4.mul(ex, ex), f32x4.mul(ez, ez)), f32x4.mul(ey, ey));
}

@inline function distance3x(shifted: bool, p: usize, offx: v128, shy: v128, vz: v128): v128 {
  return shifted ? distance3s(p, offx, shy, vz) : distance3(p, offx, vz);
}

// Grid points per block: x is re-centred (in float64) on each block's centre.
const BLOCK: i32 = 16;

// ---- IDW (eq. 1, 3D distances) ------------------------------------------------------------------------------------
@inline function idwRows(mode: i32, shifted: bool, Z: usize, OX: usize, OY: usize, OZ: usize, FL: usize, width: i32, rows: i32,
  a0: f64, a1: f64, a2: f64, a3: f64, a5: f64): void {
  const invR = f32x4.splat(hInvR), e = f32x4.splat(hE), logL2 = f32x4.splat(hLogL2), L = f32x4.splat(hL);
  const LinvR = f32x4.splat(hLInvR), cw = f32x4.splat(hCw), thr = f32x4.splat(hThr);
  const tiny = f32x4.splat(1.1754944e-38);
  const s = <f32>a1;
  const eH = REC + <usize>nH * REC_SIZE, eA = REC + <usize>nA * REC_SIZE;
  for (let r = 0; r < rows; r++) {
    recentreRow(a3 + <f64>r * a5);
    for (let j = 0; j < width; j += BLOCK) {
      const cx = a0 + (<f64>j + <f64>(BLOCK - 1) * 0.5) * a1 + <f64>r * a2;
      for (let p = REC; p < eA; p += REC_SIZE) store<f32>(p, <f32>(load<f64>(p) - cx), 32);
      for (let v = 0; v < BLOCK; v += 8) {
        const lanes = min(8, width - j - v);
        if (lanes <= 0) break;
        const base = r * width + j + v;
        const zp = Z + (<usize>base << 2);
        const k = <f32>v - <f32>(BLOCK - 1) * 0.5;
        let offx0 = f32x4(k * s, (k + 1) * s, (k + 2) * s, (k + 3) * s);
        let offx1 = f32x4((k + 4) * s, (k + 5) * s, (k + 6) * s, (k + 7) * s);
        let shy0 = f32x4.splat(0), shy1 = shy0;
        if (shifted) {
          const sp = <usize>base << 2;
          offx0 = f32x4.add(offx0, v128.load(SX + sp)); offx1 = f32x4.add(offx1, v128.load(SX + sp, 16));
          shy0 = v128.load(SY + sp); shy1 = v128.load(SY + sp, 16);
        }
        const vz0 = v128.load(zp), vz1 = v128.load(zp, 16);
        let sw0 = f32x4.splat(0), sx0 = sw0, sy0 = sw0, sz0 = sw0, sw1 = sw0, sx1 = sw0, sy1 = sw0, sz1 = sw0;
        let p = REC;
        for (; p < eH; p += REC_SIZE) {
          const w0 = weight(mode, distance3x(shifted, p, offx0, shy0, vz0), invR, e, logL2, L, LinvR);
          const w1 = weight(mode, distance3x(shifted, p, offx1, shy1, vz1), invR, e, logL2, L, LinvR);
          const ddx = v128.load32_splat(p, 20), ddy = v128.load32_splat(p, 24), ddz = v128.load32_splat(p, 28);
          sw0 = f32x4.add(sw0, w0); sx0 = f32x4.add(sx0, f32x4.mul(w0, ddx));
          sy0 = f32x4.add(sy0, f32x4.mul(w0, ddy)); sz0 = f32x4.add(sz0, f32x4.mul(w0, ddz));
          sw1 = f32x4.add(sw1, w1); sx1 = f32x4.add(sx1, f32x4.mul(w1, ddx));
          sy1 = f32x4.add(sy1, f32x4.mul(w1, ddy)); sz1 = f32x4.add(sz1, f32x4.mul(w1, ddz));
        }
        const dh0 = f32x4.max(f32x4.add(sw0, cw), tiny), dh1 = f32x4.max(f32x4.add(sw1, cw), tiny);
        // Vertical handles: only the vertical component.
        for (; p < eA; p += REC_SIZE) {
          const w0 = weight(mode, distance3x(shifted, p, offx0, shy0, vz0), invR, e, logL2, L, LinvR);
          const w1 = weight(mode, distance3x(shifted, p, offx1, shy1, vz1), invR, e, logL2, L, LinvR);
          const ddz = v128.load32_splat(p, 28);
          sw0 = f32x4.add(sw0, w0); sz0 = f32x4.add(sz0, f32x4.mul(w0, ddz));
          sw1 = f32x4.add(sw1, w1); sz1 = f32x4.add(sz1, f32x4.mul(w1, ddz));
        }
        const ob = <usize>base << 2;
        RDX = f32x4.div(sx0, dh0); RDY = f32x4.div(sy0, dh0);
        if (nR > 0 && !shifted) radial(offx0);
        storeVector(nanWhere(RDX, vz0), OX + ob, lanes); storeVector(nanWhere(RDY, vz0), OY + ob, lanes);
        RDX = f32x4.div(sx1, dh1); RDY = f32x4.div(sy1, dh1);
        if (nR > 0 && !shifted) radial(offx1);
        storeVector(nanWhere(RDX, vz1), OX + ob + 16, lanes - 4); storeVector(nanWhere(RDY, vz1), OY + ob + 16, lanes - 4);
        storeVector(nanWhere(f32x4.div(sz0, f32x4.max(f32x4.add(sw0, cw), tiny)), vz0), OZ + ob, lanes);
        storeVector(nanWhere(f32x4.div(sz1, f32x4.max(f32x4.add(sw1, cw), tiny)), vz1), OZ + ob + 16, lanes - 4);
        flagLanes(candidate(sw0, thr, vz0), base, FL, lanes);
        flagLanes(candidate(sw1, thr, vz1), base + 4, FL, lanes - 4);
      }
    }
  }
}

export function idw(mode: i32, Z: usize, OX: usize, OY: usize, OZ: usize, FL: usize, width: i32, rows: i32,
  a0: f64, a1: f64, a2: f64, a3: f64, a5: f64): i32 {
  flagCount = 0;
  if (SX != 0) {
    if (mode == 0) idwRows(0, true, Z, OX, OY, OZ, FL, width, rows, a0, a1, a2, a3, a5);
    else if (mode == 1) idwRows(1, true, Z, OX, OY, OZ, FL, width, rows, a0, a1, a2, a3, a5);
    else if (mode == 2) idwRows(2, true, Z, OX, OY, OZ, FL, width, rows, a0, a1, a2, a3, a5);
    else idwRows(3, true, Z, OX, OY, OZ, FL, width, rows, a0, a1, a2, a3, a5);
  } else if (mode == 0) idwRows(0, false, Z, OX, OY, OZ, FL, width, rows, a0, a1, a2, a3, a5);
  else if (mode == 1) idwRows(1, false, Z, OX, OY, OZ, FL, width, rows, a0, a1, a2, a3, a5);
  else if (mode == 2) idwRows(2, false, Z, OX, OY, OZ, FL, width, rows, a0, a1, a2, a3, a5);
  else idwRows(3, false, Z, OX, OY, OZ, FL, width, rows, a0, a1, a2, a3, a5);
  return flagCount;
}

// Only lanes with real cancellation (κ = (Ea + Eb)/μ > CONDITION_KAPPA) whose predicted error κ·|g|·ε exceeds
// CONDITION_LIMIT·ε (≈ 5e-4 m); the common case, κ of a few, is accurate to < 1e-3 m even with lever arms of 10 km.
const CONDITION_KAPPA: f32 = 20;
const CONDITION_LIMIT: f32 = 8000;

// ---- rigid MLS in the plane (eqs. 2–6) + IDW for z ----------------------------------------------------------------
// One pass over the handles gathers W = Σm, Σm c, Σm δ, Σm c·(c + δ) and Σm c×δ with c = p − o about the block
// origin o; the centred sums a = Σm p̂·q̂ and b = Σm p̂×q̂ follow without a second pass (docs/deformation.md).
@inline function mlsVector(hm: i32, zm: i32, shifted: bool, offx: v128, shy: v128, vz: v128, base: i32, FL: usize,
  lanes: i32, out: usize, OX: usize, OY: usize, OZ: usize, pre: bool): void {
  const hinvR = f32x4.splat(hInvR), he = f32x4.splat(hE), hlogL2 = f32x4.splat(hLogL2), hl = f32x4.splat(hL);
  const hLinvR = f32x4.splat(hLInvR);
  const zinvR = f32x4.splat(zInvR), ze = f32x4.splat(zE), zlogL2 = f32x4.splat(zLogL2), zl = f32x4.splat(zL);
  const zLinvR = f32x4.splat(zLInvR);
  const zero = f32x4.splat(0), one = f32x4.splat(1);
  let W = zero, Scx = zero, Scy = zero, Sdx = zero, Sdy = zero, Sa = zero, Sb = zero, swz = zero, sz = zero;
  // The strongest handle's weight and the sum of all the others (summed directly: W − m_max would cancel in float32
  // where one handle dominates), for the rotation's share; the pre path has no radius and needs neither.
  let mMax = zero, rest = zero;
  if (pre) {
    W = PW; Scx = PScx; Scy = PScy; Sdx = PSdx; Sdy = PSdy; Sa = PSa; Sb = PSb; swz = Pswz; sz = Psz;
  } else {
  const eH = REC + <usize>nH * REC_SIZE, eA = REC + <usize>nA * REC_SIZE;
  let p = REC, t = TAB;
  for (; p < eH; p += REC_SIZE, t += TAB_SIZE) {
    const ex = f32x4.sub(v128.load32_splat(p, 32), offx);
    const ez = f32x4.add(f32x4.sub(v128.load32_splat(p, 12), vz), v128.load32_splat(p, 16));
    let ey2 = v128.load32_splat(p, 8);
    if (shifted) { const ey = f32x4.sub(v128.load32_splat(p, 36), shy); ey2 = f32x4.mul(ey, ey); }
    const d2h = f32x4.add(f32x4.mul(ex, ex), ey2);
    let m: v128;
    if (hm == 0) m = f32x4.div(one, d2h);
    else m = weight(hm, d2h, hinvR, he, hlogL2, hl, hLinvR);
    W = f32x4.add(W, m);
    rest = f32x4.add(rest, f32x4.min(m, mMax));
    mMax = f32x4.max(mMax, m);
    Scx = f32x4.add(Scx, f32x4.mul(m, v128.load32_splat(t, 0)));
    Scy = f32x4.add(Scy, f32x4.mul(m, v128.load32_splat(t, 4)));
    Sdx = f32x4.add(Sdx, f32x4.mul(m, v128.load32_splat(p, 20)));
    Sdy = f32x4.add(Sdy, f32x4.mul(m, v128.load32_splat(p, 24)));
    Sa = f32x4.add(Sa, f32x4.mul(m, v128.load32_splat(t, 8)));
    Sb = f32x4.add(Sb, f32x4.mul(m, v128.load32_splat(t, 12)));
    // The shifted (fold-free) steps are horizontal only: their vertical sum would be thrown away.
    if (!shifted) {
      const d23 = f32x4.add(d2h, f32x4.mul(ez, ez));
      const wz = zm == 0 ? f32x4.div(one, d23) : weight(zm, d23, zinvR, ze, zlogL2, zl, zLinvR);
      swz = f32x4.add(swz, wz);
      sz = f32x4.add(sz, f32x4.mul(wz, v128.load32_splat(p, 28)));
    }
  }
  for (; !shifted && p < eA; p += REC_SIZE) {
    const wz = weight(zm, distance3x(shifted, p, offx, shy, vz), zinvR, ze, zlogL2, zl, zLinvR);
    swz = f32x4.add(swz, wz);
    sz = f32x4.add(sz, f32x4.mul(wz, v128.load32_splat(p, 28)));
  }
  }
  const some = f32x4.gt(W, zero);
  const invW = v128.and(f32x4.div(one, W), some);
  const ecx = f32x4.mul(Scx, invW), ecy = f32x4.mul(Scy, invW); // p* − o
  const dcx = f32x4.mul(Sdx, invW), dcy = f32x4.mul(Sdy, invW); // δ* = q* − p*
  const a = f32x4.sub(Sa, f32x4.mul(W, f32x4.add(f32x4.mul(ecx, f32x4.add(ecx, dcx)), f32x4.mul(ecy, f32x4.add(ecy, dcy)))));
  const b = f32x4.sub(Sb, f32x4.mul(W, f32x4.sub(f32x4.mul(ecx, dcy), f32x4.mul(ecy, dcx))));
  const mu = f32x4.sqrt(f32x4.add(f32x4.mul(a, a), f32x4.mul(b, b)));
  const has = f32x4.gt(mu, zero);
  const invMu = v128.and(f32x4.div(one, mu), has);
  const cos = v128.bitselect(f32x4.mul(a, invMu), one, has), sin = f32x4.mul(b, invMu);
  // g = p* − v = (o − v) + (p* − o); f(v) − v = R(θ)(v − p*) + q* − v = g − R(θ)g + δ*, blended with the implicit
  // counterweight.
  const gx = v128.and(f32x4.add(f32x4.sub(f32x4.splat(OXR), offx), ecx), some);
  const gy = v128.and(f32x4.sub(f32x4.add(f32x4.splat(OYR), ecy), shy), some);
  const blend = v128.and(f32x4.div(W, f32x4.add(W, f32x4.splat(hCw))), some);
  // g − R(θ)g = ((1 − cos)gx + sin·gy, (1 − cos)gy − sin·gx) with 1 − cos = b²/(μ(μ + a)) for a > 0: no difference
  // of km-sized terms (|g| can be many km, and float32 would lose millimetres there).
  const omc = v128.bitselect(f32x4.div(f32x4.mul(b, b), f32x4.mul(mu, f32x4.add(mu, a))), f32x4.sub(one, cos),
    v128.and(f32x4.gt(a, zero), has));
  // The rotation's share σ = (W − m_max)/(W − m_max + w₀) (reference.ts rotationShare). Without a radius (and on the
  // pre path, which has none) it is 1: a single handle gives a = b = 0 there exactly (c = 0 about o = that handle).
  let turn = one;
  if (hCw > 0) {
    turn = v128.and(f32x4.div(rest, f32x4.max(f32x4.add(rest, f32x4.splat(hCw)), f32x4.splat(1.1754944e-38))),
      f32x4.gt(rest, zero));
  }
  const fx = f32x4.add(f32x4.mul(turn, f32x4.add(f32x4.mul(omc, gx), f32x4.mul(sin, gy))), dcx);
  const fy = f32x4.add(f32x4.mul(turn, f32x4.sub(f32x4.mul(omc, gy), f32x4.mul(sin, gx))), dcy);
  RDX = f32x4.mul(fx, blend);
  RDY = f32x4.mul(fy, blend);
  if (nR > 0 && !shifted) radial(offx);
  // Ill-conditioned lanes: the rotation acts on v through θ and the lever arm g; float32 rounding of the sums gives
  // θ a relative error of about ε·(Ea + Eb)/μ, with Ea, Eb the magnitudes that cancel in a and b. That is large where
  // one handle dominates the weights but the block origin o is another one. Lanes whose predicted error exceeds
  // ~5e-4 m go to the reference.
  const ne = f32x4.add(f32x4.mul(ecx, ecx), f32x4.mul(ecy, ecy)), nd = f32x4.add(f32x4.mul(dcx, dcx), f32x4.mul(dcy, dcy));
  const ed = f32x4.mul(W, f32x4.sqrt(f32x4.mul(ne, nd)));
  const Ea = f32x4.add(f32x4.add(f32x4.abs(Sa), f32x4.mul(W, ne)), ed);
  const Eb = f32x4.add(f32x4.abs(Sb), ed);
  const gn = f32x4.sqrt(f32x4.add(f32x4.mul(gx, gx), f32x4.mul(gy, gy)));
  const kappa = f32x4.add(Ea, Eb);
  const illCond = v128.and(f32x4.gt(kappa, f32x4.mul(f32x4.splat(CONDITION_KAPPA), mu)),
    f32x4.gt(f32x4.mul(gn, kappa), f32x4.mul(f32x4.splat(CONDITION_LIMIT), mu)));
  // Shifted: a point within ~1 mm of a handle in 3D is so in the plane too, so W alone finds the candidates.
  const cand = shifted ? candidate(W, f32x4.splat(hThr), vz)
    : v128.or(candidate(W, f32x4.splat(hThr), vz), candidate(swz, f32x4.splat(zThr), vz));
  // Sums that overflowed float32 (weights near 2^126 times moments of km², with an α of 5 or more and a radius of
  // hundreds of km) leave a non-finite result on a lane whose weight sum is below the candidate threshold: x − x ≠ 0.
  const nonFinite = v128.not(v128.and(f32x4.eq(f32x4.sub(fx, fx), zero), f32x4.eq(f32x4.sub(fy, fy), zero)));
  flagLanes(v128.or(cand, v128.and(v128.or(illCond, nonFinite), f32x4.eq(vz, vz))), base, FL, lanes);
  const dz = f32x4.div(sz, f32x4.max(f32x4.add(swz, f32x4.splat(zCw)), f32x4.splat(1.1754944e-38)));
  storeVector(nanWhere(RDX, vz), OX + out, lanes);
  storeVector(nanWhere(RDY, vz), OY + out, lanes);
  storeVector(nanWhere(dz, vz), OZ + out, lanes);
}


// Sums of a vector accumulated by mlsPair, handed to mlsVector (pre = true).
let PW: v128 = i32x4(0, 0, 0, 0); let PScx: v128 = i32x4(0, 0, 0, 0); let PScy: v128 = i32x4(0, 0, 0, 0);
let PSdx: v128 = i32x4(0, 0, 0, 0); let PSdy: v128 = i32x4(0, 0, 0, 0); let PSa: v128 = i32x4(0, 0, 0, 0);
let PSb: v128 = i32x4(0, 0, 0, 0); let Pswz: v128 = i32x4(0, 0, 0, 0); let Psz: v128 = i32x4(0, 0, 0, 0);
let QW: v128 = i32x4(0, 0, 0, 0); let QScx: v128 = i32x4(0, 0, 0, 0); let QScy: v128 = i32x4(0, 0, 0, 0);
let QSdx: v128 = i32x4(0, 0, 0, 0); let QSdy: v128 = i32x4(0, 0, 0, 0); let QSa: v128 = i32x4(0, 0, 0, 0);
let QSb: v128 = i32x4(0, 0, 0, 0); let Qswz: v128 = i32x4(0, 0, 0, 0); let Qsz: v128 = i32x4(0, 0, 0, 0);

// The common case (α = 1, t = 2, no radius), two vectors at once, in two passes over the handles so that the
// accumulators stay in registers: the seven horizontal sums (2D weights), then the vertical IDW (3D weights).
@inline function mlsPair(offx0: v128, offx1: v128, vz0: v128, vz1: v128): void {
  const zero = f32x4.splat(0), one = f32x4.splat(1);
  const eH = REC + <usize>nH * REC_SIZE, eA = REC + <usize>nA * REC_SIZE;
  let W0 = zero, Scx0 = zero, Scy0 = zero, Sdx0 = zero, Sdy0 = zero, Sa0 = zero, Sb0 = zero;
  let W1 = zero, Scx1 = zero, Scy1 = zero, Sdx1 = zero, Sdy1 = zero, Sa1 = zero, Sb1 = zero;
  let w = WB;
  for (let p = REC, t = TAB; p < eH; p += REC_SIZE, t += TAB_SIZE) {
    const sx = v128.load32_splat(p, 32), sy2 = v128.load32_splat(p, 8);
    const ex0 = f32x4.sub(sx, offx0), ex1 = f32x4.sub(sx, offx1);
    const d2h0 = f32x4.add(f32x4.mul(ex0, ex0), sy2), d2h1 = f32x4.add(f32x4.mul(ex1, ex1), sy2);
    v128.store(w, d2h0); v128.store(w, d2h1, 16); w += 32;
    const m0 = f32x4.div(one, d2h0), m1 = f32x4.div(one, d2h1);
    W0 = f32x4.add(W0, m0); W1 = f32x4.add(W1, m1);
    let c = v128.load32_splat(t, 0);
    Scx0 = f32x4.add(Scx0, f32x4.mul(m0, c)); Scx1 = f32x4.add(Scx1, f32x4.mul(m1, c));
    c = v128.load32_splat(t, 4);
    Scy0 = f32x4.add(Scy0, f32x4.mul(m0, c)); Scy1 = f32x4.add(Scy1, f32x4.mul(m1, c));
    c = v128.load32_splat(p, 20);
    Sdx0 = f32x4.add(Sdx0, f32x4.mul(m0, c)); Sdx1 = f32x4.add(Sdx1, f32x4.mul(m1, c));
    c = v128.load32_splat(p, 24);
    Sdy0 = f32x4.add(Sdy0, f32x4.mul(m0, c)); Sdy1 = f32x4.add(Sdy1, f32x4.mul(m1, c));
    c = v128.load32_splat(t, 8);
    Sa0 = f32x4.add(Sa0, f32x4.mul(m0, c)); Sa1 = f32x4.add(Sa1, f32x4.mul(m1, c));
    c = v128.load32_splat(t, 12);
    Sb0 = f32x4.add(Sb0, f32x4.mul(m0, c)); Sb1 = f32x4.add(Sb1, f32x4.mul(m1, c));
  }
  let swz0 = zero, sz0 = zero, swz1 = zero, sz1 = zero;
  w = WB;
  let p = REC;
  for (; p < eH; p += REC_SIZE, w += 32) {
    const zh = v128.load32_splat(p, 12), zl = v128.load32_splat(p, 16);
    const ez0 = f32x4.add(f32x4.sub(zh, vz0), zl), ez1 = f32x4.add(f32x4.sub(zh, vz1), zl);
    const wz0 = f32x4.div(one, f32x4.add(v128.load(w), f32x4.mul(ez0, ez0)));
    const wz1 = f32x4.div(one, f32x4.add(v128.load(w, 16), f32x4.mul(ez1, ez1)));
    const c = v128.load32_splat(p, 28);
    swz0 = f32x4.add(swz0, wz0); swz1 = f32x4.add(swz1, wz1);
    sz0 = f32x4.add(sz0, f32x4.mul(wz0, c)); sz1 = f32x4.add(sz1, f32x4.mul(wz1, c));
  }
  for (; p < eA; p += REC_SIZE) { // vertical handles: no 2D distances from the first pass
    const wz0 = f32x4.div(one, distance3(p, offx0, vz0)), wz1 = f32x4.div(one, distance3(p, offx1, vz1));
    const c = v128.load32_splat(p, 28);
    swz0 = f32x4.add(swz0, wz0); swz1 = f32x4.add(swz1, wz1);
    sz0 = f32x4.add(sz0, f32x4.mul(wz0, c)); sz1 = f32x4.add(sz1, f32x4.mul(wz1, c));
  }
  PW = W0; PScx = Scx0; PScy = Scy0; PSdx = Sdx0; PSdy = Sdy0; PSa = Sa0; PSb = Sb0; Pswz = swz0; Psz = sz0;
  QW = W1; QScx = Scx1; QScy = Scy1; QSdx = Sdx1; QSdy = Sdy1; QSa = Sa1; QSb = Sb1; Qswz = swz1; Qsz = sz1;
}

// mlsPair for shifted points (the fold-free steps, α = 1 without a radius): each lane's own y, and no vertical sums,
// which the steps do not use.
@inline function mlsPairShifted(offx0: v128, offx1: v128, shy0: v128, shy1: v128): void {
  const zero = f32x4.splat(0), one = f32x4.splat(1);
  const eH = REC + <usize>nH * REC_SIZE;
  let W0 = zero, Scx0 = zero, Scy0 = zero, Sdx0 = zero, Sdy0 = zero, Sa0 = zero, Sb0 = zero;
  let W1 = zero, Scx1 = zero, Scy1 = zero, Sdx1 = zero, Sdy1 = zero, Sa1 = zero, Sb1 = zero;
  for (let p = REC, t = TAB; p < eH; p += REC_SIZE, t += TAB_SIZE) {
    const sx = v128.load32_splat(p, 32), sy = v128.load32_splat(p, 36);
    const ex0 = f32x4.sub(sx, offx0), ex1 = f32x4.sub(sx, offx1);
    const ey0 = f32x4.sub(sy, shy0), ey1 = f32x4.sub(sy, shy1);
    const m0 = f32x4.div(one, f32x4.add(f32x4.mul(ex0, ex0), f32x4.mul(ey0, ey0)));
    const m1 = f32x4.div(one, f32x4.add(f32x4.mul(ex1, ex1), f32x4.mul(ey1, ey1)));
    W0 = f32x4.add(W0, m0); W1 = f32x4.add(W1, m1);
    let c = v128.load32_splat(t, 0);
    Scx0 = f32x4.add(Scx0, f32x4.mul(m0, c)); Scx1 = f32x4.add(Scx1, f32x4.mul(m1, c));
    c = v128.load32_splat(t, 4);
    Scy0 = f32x4.add(Scy0, f32x4.mul(m0, c)); Scy1 = f32x4.add(Scy1, f32x4.mul(m1, c));
    c = v128.load32_splat(p, 20);
    Sdx0 = f32x4.add(Sdx0, f32x4.mul(m0, c)); Sdx1 = f32x4.add(Sdx1, f32x4.mul(m1, c));
    c = v128.load32_splat(p, 24);
    Sdy0 = f32x4.add(Sdy0, f32x4.mul(m0, c)); Sdy1 = f32x4.add(Sdy1, f32x4.mul(m1, c));
    c = v128.load32_splat(t, 8);
    Sa0 = f32x4.add(Sa0, f32x4.mul(m0, c)); Sa1 = f32x4.add(Sa1, f32x4.mul(m1, c));
    c = v128.load32_splat(t, 12);
    Sb0 = f32x4.add(Sb0, f32x4.mul(m0, c)); Sb1 = f32x4.add(Sb1, f32x4.mul(m1, c));
  }
  PW = W0; PScx = Scx0; PScy = Scy0; PSdx = Sdx0; PSdy = Sdy0; PSa = Sa0; PSb = Sb0; Pswz = zero; Psz = zero;
  QW = W1; QScx = Scx1; QScy = Scy1; QSdx = Sdx1; QSdy = Sdy1; QSa = Sa1; QSb = Sb1; Qswz = zero; Qsz = zero;
}

// Blocks of MLS_BLOCK grid points (vectors of 4 one at a time: 9 accumulators each), so that the per-block
// preparation (x re-centring, the origin o and its moments) is shared widely.
const MLS_BLOCK: i32 = BLOCK;
@inline function mlsRows(hm: i32, zm: i32, shifted: bool, Z: usize, OX: usize, OY: usize, OZ: usize, FL: usize,
  width: i32, rows: i32, a0: f64, a1: f64, a2: f64, a3: f64, a5: f64): void {
  for (let r = 0; r < rows; r++) {
    const cy = a3 + <f64>r * a5;
    recentreRow(cy);
    for (let j = 0; j < width; j += MLS_BLOCK) {
      const lanes = min(MLS_BLOCK, width - j);
      const base = r * width + j;
      const zp = Z + (<usize>base << 2);
      const cx = a0 + (<f64>j + <f64>(MLS_BLOCK - 1) * 0.5) * a1 + <f64>r * a2;
      mlsOrigin(cx, cy); // also re-centres x
      const ob = <usize>base << 2;
      const s = <f32>a1;
      for (let v = 0; v < lanes; v += 8) {
        const k = <f32>v - <f32>(MLS_BLOCK - 1) * 0.5;
        let offx0 = f32x4(k * s, (k + 1) * s, (k + 2) * s, (k + 3) * s);
        let offx1 = f32x4((k + 4) * s, (k + 5) * s, (k + 6) * s, (k + 7) * s);
        let shy0 = f32x4.splat(0), shy1 = shy0;
        if (shifted) {
          const sp = <usize>(base + v) << 2;
          offx0 = f32x4.add(offx0, v128.load(SX + sp)); offx1 = f32x4.add(offx1, v128.load(SX + sp, 16));
          shy0 = v128.load(SY + sp); shy1 = v128.load(SY + sp, 16);
        }
        const vz0 = v128.load(zp + (<usize>v << 2)), vz1 = v128.load(zp + (<usize>v << 2), 16);
        // Shifted points need no vertical sums, so they pair whatever the vertical exponent.
        const paired = hm == 0 && (shifted || zm == 0);
        if (paired) {
          if (shifted) mlsPairShifted(offx0, offx1, shy0, shy1);
          else mlsPair(offx0, offx1, vz0, vz1);
        }
        mlsVector(hm, zm, shifted, offx0, shy0, vz0, base + v, FL, lanes - v, ob + (<usize>v << 2), OX, OY, OZ, paired);
        if (lanes - v > 4) {
          PW = QW; PScx = QScx; PScy = QScy; PSdx = QSdx; PSdy = QSdy; PSa = QSa; PSb = QSb; Pswz = Qswz; Psz = Qsz;
          mlsVector(hm, zm, shifted, offx1, shy1, vz1, base + v + 4, FL, lanes - v - 4, ob + (<usize>v << 2) + 16, OX, OY, OZ,
            paired);
        }
      }
    }
  }
}

// hm, zm: weight modes of the horizontal (2D, exponent 2α) and vertical (3D, exponent t) parts; both have or both
// lack an influence radius.
export function mls(hm: i32, zm: i32, Z: usize, OX: usize, OY: usize, OZ: usize, FL: usize, width: i32, rows: i32,
  a0: f64, a1: f64, a2: f64, a3: f64, a5: f64): i32 {
  flagCount = 0;
  if (SX != 0) {
    if (hm == 0 && zm == 0) mlsRows(0, 0, true, Z, OX, OY, OZ, FL, width, rows, a0, a1, a2, a3, a5);
    else if (hm == 0 && zm == 2) mlsRows(0, 2, true, Z, OX, OY, OZ, FL, width, rows, a0, a1, a2, a3, a5);
    else if (hm == 2 && zm == 0) mlsRows(2, 0, true, Z, OX, OY, OZ, FL, width, rows, a0, a1, a2, a3, a5);
    else if (hm == 2 && zm == 2) mlsRows(2, 2, true, Z, OX, OY, OZ, FL, width, rows, a0, a1, a2, a3, a5);
    else if (hm == 1 && zm == 1) mlsRows(1, 1, true, Z, OX, OY, OZ, FL, width, rows, a0, a1, a2, a3, a5);
    else if (hm == 1 && zm == 3) mlsRows(1, 3, true, Z, OX, OY, OZ, FL, width, rows, a0, a1, a2, a3, a5);
    else if (hm == 3 && zm == 1) mlsRows(3, 1, true, Z, OX, OY, OZ, FL, width, rows, a0, a1, a2, a3, a5);
    else mlsRows(3, 3, true, Z, OX, OY, OZ, FL, width, rows, a0, a1, a2, a3, a5);
  } else {
    if (hm == 0 && zm == 0) mlsRows(0, 0, false, Z, OX, OY, OZ, FL, width, rows, a0, a1, a2, a3, a5);
    else if (hm == 0 && zm == 2) mlsRows(0, 2, false, Z, OX, OY, OZ, FL, width, rows, a0, a1, a2, a3, a5);
    else if (hm == 2 && zm == 0) mlsRows(2, 0, false, Z, OX, OY, OZ, FL, width, rows, a0, a1, a2, a3, a5);
    else if (hm == 2 && zm == 2) mlsRows(2, 2, false, Z, OX, OY, OZ, FL, width, rows, a0, a1, a2, a3, a5);
    else if (hm == 1 && zm == 1) mlsRows(1, 1, false, Z, OX, OY, OZ, FL, width, rows, a0, a1, a2, a3, a5);
    else if (hm == 1 && zm == 3) mlsRows(1, 3, false, Z, OX, OY, OZ, FL, width, rows, a0, a1, a2, a3, a5);
    else if (hm == 3 && zm == 1) mlsRows(3, 1, false, Z, OX, OY, OZ, FL, width, rows, a0, a1, a2, a3, a5);
    else mlsRows(3, 3, false, Z, OX, OY, OZ, FL, width, rows, a0, a1, a2, a3, a5);
  }
  return flagCount;
}
export { predictFloat, foldCells, foldValid } from './raster';
