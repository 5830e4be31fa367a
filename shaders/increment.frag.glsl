// An increment of the IDW deformation when only targets q moved (a drag): the weights depend on p alone, so
//   d_new = d_old + Σⱼ wⱼ·Δuⱼ / Σw   (Σw with the counterweight; the state texture holds log2 Σw, so that the ratio
//   2^(log2 wⱼ − log2 Σw) is formed without a weight that over- or underflows float32 at high exponents),
// and where a handle coincides with the vertex, d = that handle's u: it changes by Δu if it is the one that moved.
// The radial fields depend on p, radius and strength only: unchanged. Reads the previous displacement, position and
// state, writes the next (ping-pong targets). Exact up to float32 rounding, which the view bounds by a full pass
// after a number of increments.
// Defines: as deformation.frag.glsl (weights), COINCIDENCE_EPS2, KIND_VERTICAL, NODATA_LIMIT.
precision highp float;
precision highp int;
precision highp sampler2D;

uniform sampler2D uDisplacement;
uniform sampler2D uPosition;
uniform sampler2D uState;
uniform sampler2D uDeltas;     // RGBA32F, column j = moved handle j: row 0: offset from the anchor vertex (x, y), p.z,
                               // 4·anchor col + kind; row 1: Δu.xyz, handle index; row 2: anchor row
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
// The texture set's MLS sums, unused by IDW (every draw buffer needs an output).
layout(location = 3) out vec4 outSums;

#include <berann_weights>

void main() {
  ivec2 c = ivec2(gl_FragCoord.xy);
  vec4 d = texelFetch(uDisplacement, c, 0);
  vec4 pos = texelFetch(uPosition, c, 0);
  vec4 st = texelFetch(uState, c, 0);   // log2 Σw horizontal, log2 Σw all (NO_SUM: 0), coincident index horizontal, all
  outState = st;
  outSums = vec4(0.0);
  if (pos.w < NODATA_LIMIT) { outDisplacement = d; outPosition = pos; return; }
  vec3 v = vec3(uGridOrigin + float(c.x) * uGridColAxis + float(c.y) * uGridRowAxis, pos.w);
  vec3 dd = vec3(0.0);
  for (int j = 0; j < uDeltaCount; j++) {
    vec4 pk = texelFetch(uDeltas, ivec2(j, 0), 0);
    vec4 du = texelFetch(uDeltas, ivec2(j, 1), 0);
    // p − v from the handle's anchor vertex, as in deformation.frag.glsl.
    float acol = floor(pk.w * 0.25), arow = texelFetch(uDeltas, ivec2(j, 2), 0).x;
    vec2 e2 = pk.xy - ((float(c.x) - acol) * uGridColAxis + (float(c.y) - arow) * uGridRowAxis);
    float ez = pk.z - v.z;
    float d2 = dot(e2, e2) + ez * ez;
    float lw = d2 < COINCIDENCE_EPS2 ? NO_SUM : logWeightT(d2);
    bool horizontal = pk.w - 4.0 * acol != KIND_VERTICAL;
    dd.z += st.w >= 0.0 ? (st.w == du.w ? du.z : 0.0) : (st.y > 0.5 * NO_SUM ? exp2(lw - st.y) * du.z : 0.0);
    vec2 h = st.z >= 0.0 ? (st.z == du.w ? du.xy : vec2(0.0)) : (st.x > 0.5 * NO_SUM && horizontal ? exp2(lw - st.x) * du.xy : vec2(0.0));
    dd.xy += h;
  }
  outDisplacement = vec4(d.xyz + dd, d.w);
  outPosition = vec4(pos.xyz + dd, pos.w);
}
