// Interleaves the four block textures of the deformation pass (vertex 4b + k of a row is texel b of target k) into
// the displacement texture, and writes the deformed positions that the surface pass and the terrain shader read.
// MLS_SUMS = 1: the blocks hold the deformation pass's MLS sums (MLS_SUMS variant) instead; they are interleaved into
// two textures, L1, Wr, P and U, A, C per vertex (shaders/mls.glsl).
// Defines: NODATA_LIMIT, DEFORMED (0: no deformation; the block textures are not read), WITH_STATE (0/1), MLS_SUMS (0/1).
precision highp float;
precision highp int;
precision highp sampler2D;

uniform sampler2D uBlock0;
uniform sampler2D uBlock1;
uniform sampler2D uBlock2;
uniform sampler2D uBlock3;
uniform sampler2D uState0;
uniform sampler2D uState1;
uniform sampler2D uState2;
uniform sampler2D uState3;
uniform sampler2D uElevation;
uniform vec2 uGridOrigin;
uniform vec2 uGridColAxis;
uniform vec2 uGridRowAxis;

#if MLS_SUMS
layout(location = 0) out vec4 outFixed;
layout(location = 1) out vec4 outSums;

void main() {
  ivec2 c = ivec2(gl_FragCoord.xy);
  ivec2 b = ivec2(c.x / 4, c.y);
  int k = c.x - b.x * 4;
  if (k == 0) { outFixed = texelFetch(uBlock0, b, 0); outSums = texelFetch(uState0, b, 0); }
  else if (k == 1) { outFixed = texelFetch(uBlock1, b, 0); outSums = texelFetch(uState1, b, 0); }
  else if (k == 2) { outFixed = texelFetch(uBlock2, b, 0); outSums = texelFetch(uState2, b, 0); }
  else { outFixed = texelFetch(uBlock3, b, 0); outSums = texelFetch(uState3, b, 0); }
}
#else
// dx, dy, dz, 1 per grid vertex (0 where the DEM has no data)
layout(location = 0) out vec4 outDisplacement;
// deformed model position x, y, z, and the original elevation (below NODATA_LIMIT where the DEM has no data;
// the position is then the undeformed grid point at height 0)
layout(location = 1) out vec4 outPosition;
// IDW weight sums and coincident handles (see deformation.frag.glsl), for increments
layout(location = 2) out vec4 outState;
#if WITH_STATE
// The texture set's MLS sums (written by the MLS increments only): every draw buffer needs an output.
layout(location = 3) out vec4 outSums;
#endif

void main() {
  ivec2 c = ivec2(gl_FragCoord.xy);
  float z = texelFetch(uElevation, c, 0).r;
  vec4 d = vec4(0.0);
  vec4 st = vec4(0.0, 0.0, -1.0, -1.0);
#if DEFORMED
  ivec2 b = ivec2(c.x / 4, c.y);
  int k = c.x - b.x * 4;
  if (k == 0) d = texelFetch(uBlock0, b, 0);
  else if (k == 1) d = texelFetch(uBlock1, b, 0);
  else if (k == 2) d = texelFetch(uBlock2, b, 0);
  else d = texelFetch(uBlock3, b, 0);
  #if WITH_STATE
  if (k == 0) st = texelFetch(uState0, b, 0);
  else if (k == 1) st = texelFetch(uState1, b, 0);
  else if (k == 2) st = texelFetch(uState2, b, 0);
  else st = texelFetch(uState3, b, 0);
  #endif
#endif
  bool valid = z >= NODATA_LIMIT;
  outDisplacement = valid ? vec4(d.xyz, 1.0) : vec4(0.0);
  vec2 xy = uGridOrigin + float(c.x) * uGridColAxis + float(c.y) * uGridRowAxis;
  outPosition = valid ? vec4(vec3(xy, z) + d.xyz, z) : vec4(xy, 0.0, z);
  outState = st;
#if WITH_STATE
  outSums = vec4(0.0);
#endif
}
#endif
