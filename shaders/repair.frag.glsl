// Writes one patch of the fold repair (src/core/deformation/fold-repair.ts, docs/deformation.md §7) into the current
// texture set: drawn with the scissor on the patch's rectangle, it replaces the displacement there by the patch's
// (computed on the CPU in float64, as the export computes it) and writes the positions from it, as gather.frag.glsl
// does. The IDW state and MLS sums are not used with Prevent folds; they are written as zeros.
// Defines: NODATA_LIMIT, WITH_STATE (0/1).
precision highp float;
precision highp int;
precision highp sampler2D;

uniform sampler2D uPatch;        // RGBA32F, one texel per patch vertex: dx, dy, dz, 1 (0, 0, 0, 0: no data)
uniform ivec2 uPatchOrigin;      // the grid vertex of the patch's texel (0, 0)
uniform sampler2D uElevation;
uniform vec2 uGridOrigin;
uniform vec2 uGridColAxis;
uniform vec2 uGridRowAxis;

layout(location = 0) out vec4 outDisplacement;
layout(location = 1) out vec4 outPosition;
layout(location = 2) out vec4 outState;
#if WITH_STATE
layout(location = 3) out vec4 outSums;
#endif

void main() {
  ivec2 c = ivec2(gl_FragCoord.xy);
  float z = texelFetch(uElevation, c, 0).r;
  vec4 d = texelFetch(uPatch, c - uPatchOrigin, 0);
  bool valid = z >= NODATA_LIMIT && d.w > 0.5;
  outDisplacement = valid ? vec4(d.xyz, 1.0) : vec4(0.0);
  vec2 xy = uGridOrigin + float(c.x) * uGridColAxis + float(c.y) * uGridRowAxis;
  outPosition = valid ? vec4(vec3(xy, z) + d.xyz, z) : vec4(xy, 0.0, z);
  outState = vec4(0.0, 0.0, -1.0, -1.0);
#if WITH_STATE
  outSums = vec4(0.0);
#endif
}
