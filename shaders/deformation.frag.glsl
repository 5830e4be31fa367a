// The deformation of the grid vertices, evaluated once per edit. This mirrors src/core/deformation/reference.ts
// (displacementAt) term by term; docs/rendering.md lists the rearrangements made for float32 and for speed:
//  - the displacements u = q − p are stored (in float64 on the CPU) rather than q;
//  - the rigid-MLS sums are taken in a second loop over the non-vertical handles (row 3), about o, the position of
//    the handle with the largest weight (found in the first loop), and expanded about the centroids; about o the
//    expansion is well conditioned even when one handle dominates (near the influence radius), which float32 needs;
//  - cos θ − 1 is computed without cancellation;
//  - each fragment evaluates FOUR grid vertices (columns 4b … 4b+3 of one row) as the lanes of vec4s, so each handle's
//    two texels are fetched once per four vertices (texel fetches dominate on SwiftShader); the four results go to four
//    render targets (MRT) and shaders/gather.frag.glsl interleaves them into the displacement texture.
// Straight code: coincidences and masks are selects, not branches. Constants arrive as #defines from
// src/core/deformation/constants.ts (see src/render/glsl.ts).
//
// Defines: COINCIDENCE_EPS2, KIND_VERTICAL, NODATA_LIMIT, WRITE_STATE (0/1), METHOD_MLS (0/1), HAS_INFLUENCE_RADIUS (0/1),
//          EXPONENT_IS_TWO (0/1), MLS_EXPONENT_IS_TWO (0/1).
precision highp float;
precision highp int;
precision highp sampler2D;

uniform sampler2D uElevation;      // R32F, elevations; below NODATA_LIMIT where the DEM has no data
uniform sampler2D uControlPoints;  // RGBA32F; column i = handle i: row 0: p.xyz, kind; row 1: (q − p).xyz, radius;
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
uniform float uCounterweight;      // implicit counterweight R^−t, times R^t as the weights (so 1; 0 without R)
uniform float uMlsCounterweight;   // implicit counterweight R^−2α, times R^2α (so 1; 0 without R)

// Displacement of the grid vertex (4b + k, row): dx, dy, dz, 1 (0, 0, 0, 0 where the DEM has no data).
layout(location = 0) out vec4 out0;
layout(location = 1) out vec4 out1;
layout(location = 2) out vec4 out2;
layout(location = 3) out vec4 out3;
#if WRITE_STATE
// What an increment needs (shaders/increment.frag.glsl), IDW only: the weight sums of dx, dy and of dz (with the
// counterweight) and the index of the coincident handle for each (−1: none).
layout(location = 4) out vec4 state0;
layout(location = 5) out vec4 state1;
layout(location = 6) out vec4 state2;
layout(location = 7) out vec4 state3;
#endif

#include <berann_weights>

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

  // dz: IDW over all handles (3D distances). A coincident handle decides alone: the first one, as in the reference
  // (hit* are 0/1 flags, c* the coincident handle's displacement).
  vec4 wz = vec4(uCounterweight), sz = vec4(0.0), hitZ = vec4(0.0), cz = vec4(0.0), iz = vec4(-1.0);
  // dx, dy: over the non-vertical handles only.
  vec4 hitH = vec4(0.0), chx = vec4(0.0), chy = vec4(0.0), ih = vec4(-1.0);
#if METHOD_MLS
  // The position of the handle with the largest weight: the MLS sums are taken about it (second loop), which keeps
  // them well conditioned in float32 when one handle dominates.
  vec4 mMax = vec4(0.0), ox = vx, oy = vy;
#else
  vec4 wh = vec4(uCounterweight), shx = vec4(0.0), shy = vec4(0.0);
#endif

  for (int i = 0; i < uCount; i++) {
    vec4 pk = texelFetch(uControlPoints, ivec2(i, 0), 0);
    vec4 ur = texelFetch(uControlPoints, ivec2(i, 1), 0);
    float horizontal = pk.w == KIND_VERTICAL ? 0.0 : 1.0;
    vec4 ex = pk.x - vx, ey = pk.y - vy, ez = pk.z - vz;
    vec4 d2p = ex * ex + ey * ey;
    vec4 d2 = d2p + ez * ez;
    bvec4 coincident = lessThan(d2, vec4(COINCIDENCE_EPS2));
    vec4 co = mix(vec4(0.0), vec4(1.0), coincident);
    vec4 w = mix(weightT(d2), vec4(0.0), coincident);
    cz = mix(cz, vec4(ur.z), co * (1.0 - hitZ));
    iz = mix(iz, vec4(float(i)), co * (1.0 - hitZ));
    hitZ = max(hitZ, co);
    wz += w;
    sz += w * ur.z;
#if METHOD_MLS
    bvec4 coincidentPlane = lessThan(d2p, vec4(COINCIDENCE_EPS2));
    vec4 take = mix(vec4(0.0), vec4(horizontal), coincidentPlane);
    vec4 m = mix(weightM(d2p), vec4(0.0), coincidentPlane) * horizontal;
#else
    vec4 take = co * horizontal;
    vec4 m = w * horizontal;
#endif
    chx = mix(chx, vec4(ur.x), take * (1.0 - hitH));
    chy = mix(chy, vec4(ur.y), take * (1.0 - hitH));
    ih = mix(ih, vec4(float(i)), take * (1.0 - hitH));
    hitH = max(hitH, take);
#if METHOD_MLS
    bvec4 larger = greaterThan(m, mMax);
    mMax = max(m, mMax);
    ox = mix(ox, vec4(pk.x), larger);
    oy = mix(oy, vec4(pk.y), larger);
#else
    wh += m;
    shx += m * ur.x;
    shy += m * ur.y;
#endif
  }

  // reference.ts radialField, for the radial handles listed in row 2: (v − c)·k·(1 − u²)² for u = |v − c|/r < 1.
  vec4 rx = vec4(0.0), ry = vec4(0.0);
  for (int j = 0; j < uRadialCount; j++) {
    vec4 c = texelFetch(uControlPoints, ivec2(j, 2), 0);
    vec4 fx = vx - c.x, fy = vy - c.y;
    vec4 s = max(1.0 - (fx * fx + fy * fy) / (c.z * c.z), 0.0);
    vec4 f = c.w * s * s;
    rx += fx * f;
    ry += fy * f;
  }

  vec4 dx, dy;
#if METHOD_MLS
  // Rigid MLS sums about o: W = Σm, P = Σm(p − o), U = Σm·u, S = Σm|p − o|², D = Σm(p − o)·u, C = Σm(p − o)×u,
  // over the non-vertical handles (row 3); coincidences were taken in the first loop.
  vec4 W = vec4(0.0), Px = vec4(0.0), Py = vec4(0.0), Ux = vec4(0.0), Uy = vec4(0.0);
  vec4 S = vec4(0.0), D = vec4(0.0), C = vec4(0.0);
  vec4 reached = vec4(0.0); // handles with m > 0: with fewer than two there is no rotation (reference.ts)
  for (int j = 0; j < uHorizontalCount; j++) {
    vec4 c = texelFetch(uControlPoints, ivec2(j, 3), 0);
    vec4 ex = c.x - vx, ey = c.y - vy;
    vec4 d2p = ex * ex + ey * ey;
    vec4 m = mix(weightM(d2p), vec4(0.0), lessThan(d2p, vec4(COINCIDENCE_EPS2)));
    vec4 hx = c.x - ox, hy = c.y - oy;
    W += m;
    Px += m * hx;
    Py += m * hy;
    Ux += m * c.z;
    Uy += m * c.w;
    S += m * (hx * hx + hy * hy);
    D += m * (hx * c.z + hy * c.w);
    C += m * (hx * c.w - hy * c.z);
    reached += mix(vec4(0.0), vec4(1.0), greaterThan(m, vec4(0.0)));
  }
  // p* − o and u* = q* − p* (eq. 4)
  bvec4 any = greaterThan(W, vec4(0.0));
  vec4 Ws = mix(vec4(1.0), W, any);
  vec4 pbx = Px / Ws, pby = Py / Ws, ubx = Ux / Ws, uby = Uy / Ws;
  // a = Σm p̂·q̂, b = Σm p̂×q̂ with p̂ = p − p*, q̂ = q − q* = p̂ + (u − u*) (the weighted Procrustes angle, eqs. 5–6),
  // expanded about o: a = S − |P|²/W + D − P·U/W, b = C − P×U/W.
  vec4 a = (S - (Px * pbx + Py * pby)) + (D - (pbx * Ux + pby * Uy));
  vec4 b = C - (pbx * Uy - pby * Ux);
  // |(a, b)| without squaring tiny numbers (a² underflows float32 for a < 1e-19).
  vec4 big = max(abs(a), abs(b));
  vec4 bigs = mix(vec4(1.0), big, greaterThan(big, vec4(0.0)));
  vec4 n = big * sqrt((a / bigs) * (a / bigs) + (b / bigs) * (b / bigs));
  bvec4 turns = greaterThan(n * step(1.5, reached), vec4(0.0));
  vec4 ns = mix(vec4(1.0), n, turns);
  // cos θ − 1 without cancellation for small angles; θ = 0 where a = b = 0, as in the reference.
  vec4 cosm1 = mix(a / ns - 1.0, -(b * b) / (ns * (ns + a)), greaterThanEqual(a, vec4(0.0)));
  cosm1 = mix(vec4(0.0), cosm1, turns);
  vec4 sinT = mix(vec4(0.0), b / ns, turns);
  // f(v) − v = R(θ)(v − p*) + q* − v = (R(θ) − I)(v − p*) + u*, then blended with the counterweight.
  vec4 blend = W / (W + uMlsCounterweight);
  vec4 rx0 = (vx - ox) - pbx, ry0 = (vy - oy) - pby; // v − p*
  vec4 mx = (cosm1 * rx0 - sinT * ry0 + ubx) * blend;
  vec4 my = (sinT * rx0 + cosm1 * ry0 + uby) * blend;
  dx = mix(vec4(0.0), mx, any);
  dy = mix(vec4(0.0), my, any);
#else
  bvec4 any = greaterThan(wh, vec4(0.0));
  vec4 whs = mix(vec4(1.0), wh, any);
  dx = mix(vec4(0.0), shx / whs, any);
  dy = mix(vec4(0.0), shy / whs, any);
#endif
  dx = mix(dx, chx, greaterThan(hitH, vec4(0.5))) + rx;
  dy = mix(dy, chy, greaterThan(hitH, vec4(0.5))) + ry;
  vec4 wzs = mix(vec4(1.0), wz, greaterThan(wz, vec4(0.0)));
  vec4 dz = mix(mix(vec4(0.0), sz / wzs, greaterThan(wz, vec4(0.0))), cz, greaterThan(hitZ, vec4(0.5)));
  vec4 ok = mix(vec4(0.0), vec4(1.0), valid);
  out0 = vec4(dx.x, dy.x, dz.x, 1.0) * ok.x;
  out1 = vec4(dx.y, dy.y, dz.y, 1.0) * ok.y;
  out2 = vec4(dx.z, dy.z, dz.z, 1.0) * ok.z;
  out3 = vec4(dx.w, dy.w, dz.w, 1.0) * ok.w;
#if WRITE_STATE
  #if METHOD_MLS
  vec4 wh = vec4(0.0); // no increments for MLS
  #endif
  state0 = vec4(wh.x, wz.x, ih.x, iz.x);
  state1 = vec4(wh.y, wz.y, ih.y, iz.y);
  state2 = vec4(wh.z, wz.z, ih.z, iz.z);
  state3 = vec4(wh.w, wz.w, ih.w, iz.w);
#endif
}
