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
// "Show original": 1 draws the terrain as it was before the deformation, from the elevation texture and the grid's
// model-space transform (model x = uGridX · (1, col, row), y = uGridY · (1, col, row)), with normals by central
// differences as shaders/surface.frag.glsl computes them for the deformed terrain.
uniform float uOriginal;
uniform sampler2D uElevation;
uniform vec3 uGridX;
uniform vec3 uGridY;
uniform float uOrientation;      // sign of the grid transform's determinant

// Progressive bending after the local deformation (src/render/bending.ts); the identity while uBendEnabled is 0.
#include <berann_bending>

out vec3 vNormal;      // model space, exaggerated
out float vValid;      // 1 on data; far below 1 on every fragment of a triangle with a nodata corner (see below)
out float vElevation;  // original elevation: the tint follows the terrain as it moves, like the drape
out vec2 vUv;          // drape coordinates from the ORIGINAL grid position
out vec2 vGrid;

vec4 originalAt(ivec2 c) {
  vec2 g = vec2(c);
  return vec4(dot(uGridX, vec3(1.0, g)), dot(uGridY, vec3(1.0, g)), 0.0, 0.0)
    + texelFetch(uElevation, c, 0).r * vec4(0.0, 0.0, 1.0, 1.0);
}

// The neighbour at n if it exists and has data, else the centre itself (as surface.frag.glsl).
vec4 originalNeighbour(ivec2 n, vec4 centre) {
  ivec2 size = ivec2(uGridSize);
  vec4 v = originalAt(clamp(n, ivec2(0), size - 1));
  bool inside = n.x >= 0 && n.y >= 0 && n.x < size.x && n.y < size.y;
  return inside && v.w >= NODATA_LIMIT ? v : centre;
}

vec3 originalNormal(ivec2 c, vec4 o) {
  vec4 east = originalNeighbour(c + ivec2(1, 0), o), west = originalNeighbour(c - ivec2(1, 0), o);
  vec4 next = originalNeighbour(c + ivec2(0, 1), o), prev = originalNeighbour(c - ivec2(0, 1), o);
  vec3 n = cross(east.xyz - west.xyz, next.xyz - prev.xyz) * uOrientation;
  float len = length(n);
  return len > 0.0 ? n / len : vec3(0.0, 0.0, 1.0);
}

void main() {
  ivec2 c = ivec2(grid);
  vec4 m;
  vec3 n;
  if (uOriginal > 0.5) {
    m = originalAt(c);
    n = originalNormal(c, m);
  } else {
    m = texelFetch(uPosition, c, 0);
    n = texelFetch(uSurface, c, 0).xyz;
  }
  bool valid = m.w >= NODATA_LIMIT;
  m.z = valid ? m.z : uElevationFloor;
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
