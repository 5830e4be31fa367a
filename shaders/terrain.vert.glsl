// The terrain: each vertex carries only its grid (col, row); its deformed position, original elevation and normal
// are fetched from the textures the per-edit passes wrote, so a deformed frame costs exactly what an undeformed one
// does (the deformation itself was evaluated once per edit).
// Model space (x east, y north, z up) maps to three.js as (x, z·exaggeration, −y).
// Defines: NODATA_LIMIT.
precision highp float;
precision highp int;
precision highp sampler2D;

in vec2 grid;

uniform mat4 modelViewMatrix;
uniform mat4 projectionMatrix;
uniform sampler2D uPosition;     // deformed model position xyz, w = original elevation (< NODATA_LIMIT: no data)
uniform sampler2D uSurface;      // model-space normal xyz, fold flag w
uniform vec2 uGridSize;
uniform float uExaggeration;
uniform float uElevationFloor;   // where nodata vertices are parked (their triangles are discarded)

// Progressive bending after the local deformation (src/render/bending.ts); the identity while uBendEnabled is 0.
#include <berann_bending>

out vec3 vNormal;      // model space, exaggerated
out float vValid;      // 1 on data; far below 1 on every fragment of a triangle with a nodata corner (see below)
out float vElevation;  // original elevation: the tint follows the terrain as it moves, like the drape
out vec2 vUv;          // drape coordinates from the ORIGINAL grid position
out vec2 vGrid;

void main() {
  ivec2 c = ivec2(grid);
  vec4 m = texelFetch(uPosition, c, 0);
  bool valid = m.w >= NODATA_LIMIT;
  m.z = valid ? m.z : uElevationFloor;
  vec3 n = texelFetch(uSurface, c, 0).xyz;
  if (valid) { vec3 unbent = m.xyz; m.xyz = bend(unbent); n = bendNormal(unbent, m.xyz, n); }
  vNormal = vec3(n.xy, n.z / uExaggeration);
  // A nodata corner weighs −1e6, so its triangle's fragments all fall under the fragment shader's 0.999 and are
  // discarded; with 0 there, the few within 0.1 % of the opposite edge passed and a sliver of the triangle was drawn.
  vValid = valid ? 1.0 : -1.0e6;
  vElevation = valid ? m.w : uElevationFloor;
  vUv = (grid + 0.5) / uGridSize;
  vGrid = grid;
  gl_Position = projectionMatrix * modelViewMatrix * vec4(m.x, m.z * uExaggeration, -m.y, 1.0);
}
