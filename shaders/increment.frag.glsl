// An increment of the IDW deformation when only targets q moved (a drag): the weights depend on p alone, so
//   d_new = d_old + Σⱼ wⱼ·Δuⱼ / Σw   (Σw with the counterweight, from the state texture),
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
uniform sampler2D uDeltas;     // RGBA32F, column j = moved handle j: row 0: p.xyz, kind; row 1: Δu.xyz, handle index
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

#include <berann_weights>

void main() {
  ivec2 c = ivec2(gl_FragCoord.xy);
  vec4 d = texelFetch(uDisplacement, c, 0);
  vec4 pos = texelFetch(uPosition, c, 0);
  vec4 st = texelFetch(uState, c, 0);   // Σw horizontal, Σw all, coincident index horizontal, coincident index all
  outState = st;
  if (pos.w < NODATA_LIMIT) { outDisplacement = d; outPosition = pos; return; }
  vec3 v = vec3(uGridOrigin + float(c.x) * uGridColAxis + float(c.y) * uGridRowAxis, pos.w);
  vec3 dd = vec3(0.0);
  for (int j = 0; j < uDeltaCount; j++) {
    vec4 pk = texelFetch(uDeltas, ivec2(j, 0), 0);
    vec4 du = texelFetch(uDeltas, ivec2(j, 1), 0);
    vec3 e = pk.xyz - v;
    float d2 = dot(e, e);
    float w = d2 < COINCIDENCE_EPS2 ? 0.0 : weightT(vec4(d2)).x;
    bool horizontal = pk.w != KIND_VERTICAL;
    dd.z += st.w >= 0.0 ? (st.w == du.w ? du.z : 0.0) : (st.y > 0.0 ? w * du.z / st.y : 0.0);
    vec2 h = st.z >= 0.0 ? (st.z == du.w ? du.xy : vec2(0.0)) : (st.x > 0.0 && horizontal ? w * du.xy / st.x : vec2(0.0));
    dd.xy += h;
  }
  outDisplacement = vec4(d.xyz + dd, d.w);
  outPosition = vec4(pos.xyz + dd, pos.w);
}
