// The deformation of the grid vertices, evaluated once per edit. This mirrors src/core/deformation/reference.ts
// (displacementAt) term by term; docs/rendering.md lists the rearrangements made for float32 and for speed:
//  - the displacements u = q − p are stored (in float64 on the CPU) rather than q;
//  - rows 0–1 give each handle as its nearest grid vertex and its offset from it, so that p − v is formed with exact
//    integer grid steps and keeps float32's relative precision (absolute km-sized coordinates lose millimetres);
//  - weights are normalised (shaders/weights.glsl): IDW's in units of the largest weight so far (the sums are
//    rescaled when it rises), so that no weight overflows or underflows float32 at any exponent the UI allows;
//  - the rigid-MLS sums are taken in a second loop over the non-vertical handles (row 3), about o, the position of
//    the handle k with the largest weight (found in the first loop), and expanded about the centroids; about o the
//    expansion is well conditioned even when one handle dominates (near the influence radius), which float32 needs.
//    The sums leave k out and are taken in units of the SECOND largest weight: the rotation rests on the handles
//    other than k, however small their weights are beside k's (at α = 10 they are below 10⁻³⁸ of it a few metres from
//    a handle); k enters through γ = (second largest weight)/(k's weight) ∈ [0, 1];
//  - cos θ − 1 is computed without cancellation;
//  - each fragment evaluates FOUR grid vertices (columns 4b … 4b+3 of one row) as the lanes of vec4s, so each handle's
//    two texels are fetched once per four vertices (texel fetches dominate on SwiftShader); the four results go to four
//    render targets (MRT) and shaders/gather.frag.glsl interleaves them into the displacement texture.
// Straight code: coincidences and masks are selects, not branches. Constants arrive as #defines from
// src/core/deformation/constants.ts (see src/render/glsl.ts).
//
// Fold-free steps (FOLD_FREE = 1; docs/deformation.md §7): one pass per step k. The pass evaluates the step's
// handles' field at the position the earlier steps reached, x = v + (the previous pass's displacement, uPrevious),
// at the original elevation, and adds it to that displacement; the first step (uFirstStep) starts from v and also
// computes dz (its rows 0–1 hold every handle with its own δz), the later ones keep the previous dz; the last step
// then applies the radial fields of row 2 (centred at their targets) one after another at the position reached.
//
// MLS sums (MLS_SUMS = 1, with WRITE_STATE and METHOD_MLS, not FOLD_FREE): instead of displacements, the pass writes the
// rigid-MLS sums of each vertex (targets 0–3: L1, Wr, P; targets 4–7: U, A, C; see shaders/mls.glsl), from which the
// drag increments of shaders/mls-increment.frag.glsl start.
//
// Defines: COINCIDENCE_EPS2, KIND_VERTICAL, NODATA_LIMIT, WRITE_STATE (0/1), METHOD_MLS (0/1), HAS_INFLUENCE_RADIUS (0/1),
//          EXPONENT_IS_TWO (0/1), MLS_EXPONENT_IS_TWO (0/1), FOLD_FREE (0/1), MLS_SUMS (0/1).
precision highp float;
precision highp int;
precision highp sampler2D;

uniform sampler2D uElevation;      // R32F, elevations; below NODATA_LIMIT where the DEM has no data
uniform sampler2D uControlPoints;  // RGBA32F; column i = handle i: row 0: offset of p from its anchor vertex (x, y),
                                   // p.z, 4·anchor col + kind; row 1: (q − p).xyz, anchor row;
                                   // row 2, column j = the j-th radial handle: p.x, p.y, radius, strength;
                                   // row 3, column j = the j-th non-vertical handle: p.x, p.y, u.x, u.y
uniform int uCount;                // number of handles
uniform int uRadialCount;          // number of radial handles listed in row 2
uniform int uHorizontalCount;      // number of non-vertical handles listed in row 3
uniform ivec2 uSize;               // grid width, height
uniform vec2 uGridOrigin;          // model (x, y) of grid vertex (0, 0)
uniform vec2 uGridColAxis;         // model (x, y) step per column
uniform vec2 uGridRowAxis;         // model (x, y) step per row
uniform float uExponent;           // IDW exponent t
uniform float uMlsExponent;        // MLS weight exponent 2α
uniform float uRadius;             // influence radius R (HAS_INFLUENCE_RADIUS only)
// The implicit counterweight (with an influence radius) has level 0: base 1 in the shader's R-scaled units.
#if FOLD_FREE
uniform sampler2D uPrevious;       // RGBA32F, one texel per vertex: the displacement after the earlier steps
uniform bool uFirstStep;           // step 0: no earlier displacement; dz is computed here
#endif

// Displacement of the grid vertex (4b + k, row): dx, dy, dz, 1 (0, 0, 0, 0 where the DEM has no data).
layout(location = 0) out vec4 out0;
layout(location = 1) out vec4 out1;
layout(location = 2) out vec4 out2;
layout(location = 3) out vec4 out3;
#if WRITE_STATE
// What an increment needs (shaders/increment.frag.glsl), IDW only: log2 of the weight sums of dx, dy and of dz (with
// the counterweight; NO_SUM for 0) and the index of the coincident handle for each (−1: none).
layout(location = 4) out vec4 state0;
layout(location = 5) out vec4 state1;
layout(location = 6) out vec4 state2;
layout(location = 7) out vec4 state3;
#endif

#include <berann_weights>
#include <berann_mls>

void main() {
  int row = int(gl_FragCoord.y);
  int col0 = int(gl_FragCoord.x) * 4;
  vec4 cols = vec4(float(col0), float(col0 + 1), float(col0 + 2), float(col0 + 3));
  vec4 vz = vec4(
    texelFetch(uElevation, ivec2(min(col0, uSize.x - 1), row), 0).r,
    texelFetch(uElevation, ivec2(min(col0 + 1, uSize.x - 1), row), 0).r,
    texelFetch(uElevation, ivec2(min(col0 + 2, uSize.x - 1), row), 0).r,
    texelFetch(uElevation, ivec2(min(col0 + 3, uSize.x - 1), row), 0).r);
  bvec4 valid = greaterThanEqual(vz, vec4(NODATA_LIMIT));
  vz = mix(vec4(0.0), vz, valid);
  vec4 vx = uGridOrigin.x + cols * uGridColAxis.x + float(row) * uGridRowAxis.x;
  vec4 vy = uGridOrigin.y + cols * uGridColAxis.y + float(row) * uGridRowAxis.y;
#if FOLD_FREE
  // Where the earlier steps took the vertices: x = v + (offx, offy); prevz = their dz (from the first step).
  vec4 offx = vec4(0.0), offy = vec4(0.0), prevz = vec4(0.0);
  if (!uFirstStep) {
    vec4 q0 = texelFetch(uPrevious, ivec2(min(col0, uSize.x - 1), row), 0);
    vec4 q1 = texelFetch(uPrevious, ivec2(min(col0 + 1, uSize.x - 1), row), 0);
    vec4 q2 = texelFetch(uPrevious, ivec2(min(col0 + 2, uSize.x - 1), row), 0);
    vec4 q3 = texelFetch(uPrevious, ivec2(min(col0 + 3, uSize.x - 1), row), 0);
    offx = vec4(q0.x, q1.x, q2.x, q3.x);
    offy = vec4(q0.y, q1.y, q2.y, q3.y);
    prevz = vec4(q0.z, q1.z, q2.z, q3.z);
  }
#endif

#if HAS_INFLUENCE_RADIUS
  // The implicit counterweight: level 0, weight 1 in its own units.
  vec4 startLevel = vec4(0.0), startWeight = vec4(1.0);
#else
  vec4 startLevel = vec4(NO_LEVEL), startWeight = vec4(0.0);
#endif
  // dz: IDW over all handles (3D distances), weights in units of level Lz (the largest so far). A coincident handle
  // decides alone: the first one, as in the reference (hit* are 0/1 flags, c* the coincident handle's displacement).
  vec4 Lz = startLevel, wz = startWeight, sz = vec4(0.0), hitZ = vec4(0.0), cz = vec4(0.0), iz = vec4(-1.0);
  // dx, dy: over the non-vertical handles only.
  vec4 hitH = vec4(0.0), chx = vec4(0.0), chy = vec4(0.0), ih = vec4(-1.0);
#if METHOD_MLS
  // The two largest MLS weight levels (L1 of handle k, at o, with displacement uk; L2 of any other handle), and k's
  // index among the non-vertical handles (row 3): the MLS sums are taken about o and in units of the second.
  // o is kept as o − v (eo), which the anchored positions give precisely.
  vec4 L1 = vec4(NO_LEVEL), L2 = vec4(NO_LEVEL), kIdx = vec4(-1.0), eox = vec4(0.0), eoy = vec4(0.0);
  vec4 ukx = vec4(0.0), uky = vec4(0.0);
  float jH = 0.0;
#else
  vec4 Lh = startLevel, wh = startWeight, shx = vec4(0.0), shy = vec4(0.0);
#endif

  for (int i = 0; i < uCount; i++) {
    vec4 pk = texelFetch(uControlPoints, ivec2(i, 0), 0);
    vec4 ur = texelFetch(uControlPoints, ivec2(i, 1), 0);
    // p − v from the handle's offset to its anchor vertex (col, row = ur.w): exact integer steps, so p − v keeps
    // float32's relative precision (a handle on a vertex is exactly on it).
    float acol = floor(pk.w * 0.25);
    bool vertical = pk.w - 4.0 * acol == KIND_VERTICAL;
    float horizontal = vertical ? 0.0 : 1.0;
    vec4 dc = cols - acol;
    float dr = float(row) - ur.w;
    vec4 ex = pk.x - (dc * uGridColAxis.x + dr * uGridRowAxis.x);
    vec4 ey = pk.y - (dc * uGridColAxis.y + dr * uGridRowAxis.y);
    vec4 ez = pk.z - vz;
#if FOLD_FREE
    ex -= offx;
    ey -= offy;
#endif
    vec4 d2p = ex * ex + ey * ey;
    vec4 d2 = d2p + ez * ez;
    bvec4 coincident = lessThan(d2, vec4(COINCIDENCE_EPS2));
    vec4 co = mix(vec4(0.0), vec4(1.0), coincident);
    cz = mix(cz, vec4(ur.z), co * (1.0 - hitZ));
    iz = mix(iz, vec4(float(i)), co * (1.0 - hitZ));
    hitZ = max(hitZ, co);
    vec4 lz = levelT(d2, coincident);
#if PLAIN_T
    vec4 w = max(lz, 0.0);
    wz += w;
    sz += w * ur.z;
#else
    vec4 w, keep;
    addLevel(lz, Lz, w, keep);
    wz = wz * keep + w;
    sz = sz * keep + w * ur.z;
#endif
#if METHOD_MLS
    bvec4 coincidentPlane = lessThan(d2p, vec4(COINCIDENCE_EPS2));
    vec4 take = mix(vec4(0.0), vec4(horizontal), coincidentPlane);
    vec4 lm = levelM(d2p, vertical ? bvec4(true) : coincidentPlane);
#else
    vec4 take = co * horizontal;
#endif
    chx = mix(chx, vec4(ur.x), take * (1.0 - hitH));
    chy = mix(chy, vec4(ur.y), take * (1.0 - hitH));
    ih = mix(ih, vec4(float(i)), take * (1.0 - hitH));
    hitH = max(hitH, take);
#if METHOD_MLS
    bvec4 larger = greaterThan(lm, L1);
    L2 = mix(max(L2, lm), L1, larger);
    L1 = max(L1, lm);
    kIdx = mix(kIdx, vec4(jH), larger);
    eox = mix(eox, ex, larger);
    eoy = mix(eoy, ey, larger);
    ukx = mix(ukx, vec4(ur.x), larger);
    uky = mix(uky, vec4(ur.y), larger);
    jH += horizontal;
#elif PLAIN_T
    wh += w * horizontal;
    shx += w * horizontal * ur.x;
    shy += w * horizontal * ur.y;
#else
    vec4 wH, keepH;
    addLevel(vertical ? vec4(NO_WEIGHT) : lz, Lh, wH, keepH);
    wh = wh * keepH + wH;
    shx = shx * keepH + wH * ur.x;
    shy = shy * keepH + wH * ur.y;
#endif
  }

  vec4 dx, dy;
#if METHOD_MLS
  // Rigid MLS sums about o over the non-vertical handles but k (row 3), in units of the second largest weight (level
  // L2): Wr = Σm, P = Σm(p − o), U = Σm·u, S = Σm|p − o|², D = Σm(p − o)·u, C = Σm(p − o)×u. Handle k (p − o = 0)
  // adds only its weight 1/γ to W and uk/γ to U. Coincidences were taken in the first loop.
  vec4 Wr = vec4(0.0), Px = vec4(0.0), Py = vec4(0.0), Ux = vec4(0.0), Uy = vec4(0.0);
  vec4 S = vec4(0.0), D = vec4(0.0), C = vec4(0.0);
  for (int j = 0; j < uHorizontalCount; j++) {
    vec4 c = texelFetch(uControlPoints, ivec2(j, 3), 0);
    vec4 ex = c.x - vx, ey = c.y - vy;
#if FOLD_FREE
    ex -= offx;
    ey -= offy;
#endif
    vec4 d2p = ex * ex + ey * ey;
    bvec4 none = notEqual(vec4(lessThan(d2p, vec4(COINCIDENCE_EPS2))) + vec4(equal(kIdx, vec4(float(j)))), vec4(0.0));
    vec4 m = mix(relM(levelM(d2p, none), L2), vec4(0.0), none);
    vec4 hx = ex - eox, hy = ey - eoy; // p − o
    Wr += m;
    Px += m * hx;
    Py += m * hy;
    Ux += m * c.z;
    Uy += m * c.w;
    S += m * (hx * hx + hy * hy);
    D += m * (hx * c.z + hy * c.w);
    C += m * (hx * c.w - hy * c.z);
  }
#if MLS_SUMS
  // The sums an MLS drag increment starts from (shaders/mls-increment.frag.glsl): what depends on the positions only,
  // and what is linear in the other handles' u. Nothing else is needed from this variant.
  out0 = vec4(L1.x, Wr.x, Px.x, Py.x);
  out1 = vec4(L1.y, Wr.y, Px.y, Py.y);
  out2 = vec4(L1.z, Wr.z, Px.z, Py.z);
  out3 = vec4(L1.w, Wr.w, Px.w, Py.w);
  vec4 A = S + D;
  state0 = vec4(Ux.x, Uy.x, A.x, C.x);
  state1 = vec4(Ux.y, Uy.y, A.y, C.y);
  state2 = vec4(Ux.z, Uy.z, A.z, C.z);
  state3 = vec4(Ux.w, Uy.w, A.w, C.w);
  return;
#endif
  mlsRigid(L1, L2, Wr, Px, Py, Ux, Uy, S + D, C, eox, eoy, ukx, uky, dx, dy);
#else
  bvec4 any = greaterThan(wh, vec4(0.0));
  vec4 whs = mix(vec4(1.0), wh, any);
  dx = mix(vec4(0.0), shx / whs, any);
  dy = mix(vec4(0.0), shy / whs, any);
#endif
  dx = mix(dx, chx, greaterThan(hitH, vec4(0.5)));
  dy = mix(dy, chy, greaterThan(hitH, vec4(0.5)));
  vec4 wzs = mix(vec4(1.0), wz, greaterThan(wz, vec4(0.0)));
  vec4 dz = mix(mix(vec4(0.0), sz / wzs, greaterThan(wz, vec4(0.0))), cz, greaterThan(hitZ, vec4(0.5)));
#if FOLD_FREE
  // This step's field is added to the earlier steps' displacement; dz stays the first step's.
  dx += offx;
  dy += offy;
  if (!uFirstStep) dz = prevz;
#endif

  // reference.ts radialField, for the radial handles listed in row 2: (x − c)·k·(1 − u²)² for u = |x − c|/r < 1,
  // x = v (plain: the fields are added), or (fold-free, last step) the position reached so far, each field applied
  // after the ones before it (x − c = (v − c) + the displacement so far).
  vec4 rx = vec4(0.0), ry = vec4(0.0);
  for (int j = 0; j < uRadialCount; j++) {
    vec4 c = texelFetch(uControlPoints, ivec2(j, 2), 0);
    vec4 fx = vx - c.x, fy = vy - c.y;
#if FOLD_FREE
    fx += dx + rx;
    fy += dy + ry;
#endif
    vec4 s = max(1.0 - (fx * fx + fy * fy) / (c.z * c.z), 0.0);
    vec4 f = c.w * s * s;
    rx += fx * f;
    ry += fy * f;
  }
  dx += rx;
  dy += ry;
  vec4 ok = mix(vec4(0.0), vec4(1.0), valid);
  out0 = vec4(dx.x, dy.x, dz.x, 1.0) * ok.x;
  out1 = vec4(dx.y, dy.y, dz.y, 1.0) * ok.y;
  out2 = vec4(dx.z, dy.z, dz.z, 1.0) * ok.z;
  out3 = vec4(dx.w, dy.w, dz.w, 1.0) * ok.w;
#if WRITE_STATE
  // log2 of the true (R-scaled) weight sums, NO_SUM for 0: what the increments divide by.
  #if METHOD_MLS
  // MLS (shaders/mls-increment.frag.glsl): x = the strongest handle k's index in row 3 (−1: none in reach), or
  // −2 − the index of the handle the vertex coincides with in the plane; z = the second largest level L2.
  vec4 code = mix(mix(vec4(-1.0), kIdx, greaterThan(L1, vec4(0.5 * NO_LEVEL))), -2.0 - ih, greaterThan(hitH, vec4(0.5)));
  #elif PLAIN_T
  vec4 lsumH = mix(vec4(NO_SUM), log2(wh), greaterThan(wh, vec4(0.0)));
  #else
  vec4 lsumH = mix(vec4(NO_SUM), log2(wh) + uExponent * Lh, greaterThan(wh, vec4(0.0)));
  #endif
  #if PLAIN_T
  vec4 lsumZ = mix(vec4(NO_SUM), log2(wz), greaterThan(wz, vec4(0.0)));
  #else
  vec4 lsumZ = mix(vec4(NO_SUM), log2(wz) + uExponent * Lz, greaterThan(wz, vec4(0.0)));
  #endif
  #if METHOD_MLS
  state0 = vec4(code.x, lsumZ.x, L2.x, iz.x);
  state1 = vec4(code.y, lsumZ.y, L2.y, iz.y);
  state2 = vec4(code.z, lsumZ.z, L2.z, iz.z);
  state3 = vec4(code.w, lsumZ.w, L2.w, iz.w);
  #else
  state0 = vec4(lsumH.x, lsumZ.x, ih.x, iz.x);
  state1 = vec4(lsumH.y, lsumZ.y, ih.y, iz.y);
  state2 = vec4(lsumH.z, lsumZ.z, ih.z, iz.z);
  state3 = vec4(lsumH.w, lsumZ.w, ih.w, iz.w);
  #endif
#endif
}
