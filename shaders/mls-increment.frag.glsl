// An increment of the MLS deformation when only targets q moved (a drag). The MLS weights m and the strongest handle
// k depend on the positions p alone, so of the sums of shaders/mls.glsl only U = Σm·u, A = … + Σm(p − o)·u and
// C = Σm(p − o)×u change: by m_j·(Δu_j, (p_j − o)·Δu_j, (p_j − o)×Δu_j) for each moved handle j other than k (one
// handle evaluated per vertex, not all of them); a move of k itself changes only u_k. The displacement then changes by
// mlsRigid(new sums, new u_k) − mlsRigid(old sums, old u_k) (both in one call, as lanes x and y); the radial fields
// depend on p, radius and strength only and stay in it unchanged. Where the vertex coincides in the plane with a
// handle, (dx, dy) is that handle's u: it changes by Δu if it is the one that moved. dz is IDW, incremented as in
// shaders/increment.frag.glsl. Reads the previous displacement, position, state and sums, writes the next (ping-pong
// targets); the position-only sums (uFixed) are read only. Exact up to float32 rounding, which the view bounds by a
// full evaluation after a number of increments.
// Defines: as deformation.frag.glsl (weights), COINCIDENCE_EPS2, KIND_VERTICAL, NODATA_LIMIT.
precision highp float;
precision highp int;
precision highp sampler2D;

uniform sampler2D uDisplacement;
uniform sampler2D uPosition;
uniform sampler2D uState;          // code (k, −1: none in reach, −2 − i: coincident with handle i), log2 Σw of dz, L2, dz's coincident handle
uniform sampler2D uSums;           // U.x, U.y, A, C
uniform sampler2D uFixed;          // L1, Wr, P.x, P.y
uniform sampler2D uControlPoints;  // the control-point texture of the new targets; row 3, column j: p.x, p.y, u.x, u.y
uniform sampler2D uDeltas;         // RGBA32F, column j = moved handle j: row 0: offset from the anchor vertex (x, y), p.z,
                                   // 4·anchor col + kind; row 1: Δu.xyz, handle index; row 2: anchor row, index in
                                   // row 3 of the control points (−1: vertical)
uniform int uDeltaCount;
uniform vec2 uGridOrigin;
uniform vec2 uGridColAxis;
uniform vec2 uGridRowAxis;
uniform float uExponent;
uniform float uMlsExponent;
uniform float uRadius;

layout(location = 0) out vec4 outDisplacement;
layout(location = 1) out vec4 outPosition;
layout(location = 2) out vec4 outState;
layout(location = 3) out vec4 outSums;

#include <berann_weights>
#include <berann_mls>

void main() {
  ivec2 c = ivec2(gl_FragCoord.xy);
  vec4 d = texelFetch(uDisplacement, c, 0);
  vec4 pos = texelFetch(uPosition, c, 0);
  vec4 st = texelFetch(uState, c, 0);
  vec4 sums = texelFetch(uSums, c, 0);
  outState = st;
  if (pos.w < NODATA_LIMIT) { outDisplacement = d; outPosition = pos; outSums = sums; return; }
  vec3 v = vec3(uGridOrigin + float(c.x) * uGridColAxis + float(c.y) * uGridRowAxis, pos.w);
  float code = st.x;
  bool strongest = code >= 0.0;
  // The strongest handle k: o − v and its u now (from row 3 of the new control points).
  vec4 ck = texelFetch(uControlPoints, ivec2(max(int(code), 0), 3), 0);
  vec2 eo = ck.xy - v.xy;
  vec2 ukNew = ck.zw, ukOld = ck.zw;
  vec4 next = sums;
  vec3 dd = vec3(0.0);
  for (int j = 0; j < uDeltaCount; j++) {
    vec4 pk = texelFetch(uDeltas, ivec2(j, 0), 0);
    vec4 du = texelFetch(uDeltas, ivec2(j, 1), 0);
    vec4 r2 = texelFetch(uDeltas, ivec2(j, 2), 0);
    // p − v from the handle's anchor vertex, as in deformation.frag.glsl.
    float acol = floor(pk.w * 0.25);
    vec2 e2 = pk.xy - ((float(c.x) - acol) * uGridColAxis + (float(c.y) - r2.x) * uGridRowAxis);
    float ez = pk.z - v.z;
    float d2p = dot(e2, e2), d2 = d2p + ez * ez;
    float lw = d2 < COINCIDENCE_EPS2 ? NO_SUM : logWeightT(d2);
    dd.z += st.w >= 0.0 ? (st.w == du.w ? du.z : 0.0) : (st.y > 0.5 * NO_SUM ? exp2(lw - st.y) * du.z : 0.0);
    // The plane: a coincident handle decides alone; else handle k moves only u_k, another (non-vertical) one its terms.
    if (code < -1.5) {
      if (-2.0 - code == du.w) dd.xy += du.xy;
    } else if (strongest && r2.y >= 0.0) {
      if (r2.y == code) {
        ukOld -= du.xy;
      } else if (d2p >= COINCIDENCE_EPS2) {
        float m = relM(levelM(vec4(d2p), bvec4(false)), vec4(st.z)).x;
        vec2 h = e2 - eo; // p_j − o
        next += m * vec4(du.xy, dot(h, du.xy), h.x * du.y - h.y * du.x);
      }
    }
  }
  if (strongest) {
    vec4 f = texelFetch(uFixed, c, 0);
    vec4 mx, my;
    mlsRigid(vec4(f.x), vec4(st.z), vec4(f.y), vec4(f.z), vec4(f.w), vec4(sums.x, next.x, 0.0, 0.0),
      vec4(sums.y, next.y, 0.0, 0.0), vec4(sums.z, next.z, 0.0, 0.0), vec4(sums.w, next.w, 0.0, 0.0),
      vec4(eo.x), vec4(eo.y), vec4(ukOld.x, ukNew.x, 0.0, 0.0), vec4(ukOld.y, ukNew.y, 0.0, 0.0), mx, my);
    dd.xy += vec2(mx.y - mx.x, my.y - my.x);
  }
  outDisplacement = vec4(d.xyz + dd, d.w);
  outPosition = vec4(pos.xyz + dd, pos.w);
  outSums = next;
}
