// The terrain: each vertex carries only its grid (col, row); elevation, displacement and normal are fetched from
// textures, so a deformed frame costs the same as an undeformed one (the deformation itself was evaluated once per edit).
// Model space (x east, y north, z up) maps to three.js as (x, z·exaggeration, −y).
// Defines: NODATA_LIMIT, DEFORMED (0/1).
precision highp float;
precision highp int;
precision highp sampler2D;

in vec2 grid;

uniform mat4 modelViewMatrix;
uniform mat4 projectionMatrix;
uniform sampler2D uElevation;
uniform sampler2D uDisplacement;
uniform sampler2D uSurface;
uniform vec2 uGridOrigin;
uniform vec2 uGridColAxis;
uniform vec2 uGridRowAxis;
uniform vec2 uGridSize;
uniform float uExaggeration;
uniform float uElevationFloor;   // where nodata vertices are parked (their triangles are discarded)

out vec3 vNormal;      // model space, exaggerated
out float vValid;      // 1 on data, < 1 on any triangle that touches a nodata vertex
out float vElevation;  // original elevation: the tint follows the terrain as it moves, like the drape
out vec2 vUv;          // drape coordinates from the ORIGINAL grid position
out vec2 vGrid;

void main() {
  ivec2 c = ivec2(grid);
  float z = texelFetch(uElevation, c, 0).r;
  bool valid = z >= NODATA_LIMIT;
  z = valid ? z : uElevationFloor;
  vec3 m = vec3(uGridOrigin + grid.x * uGridColAxis + grid.y * uGridRowAxis, z);
#if DEFORMED
  m += texelFetch(uDisplacement, c, 0).xyz;
#endif
  vec3 n = texelFetch(uSurface, c, 0).xyz;
  vNormal = vec3(n.xy, n.z / uExaggeration);
  vValid = valid ? 1.0 : 0.0;
  vElevation = z;
  vUv = (grid + 0.5) / uGridSize;
  vGrid = grid;
  gl_Position = projectionMatrix * modelViewMatrix * vec4(m.x, m.z * uExaggeration, -m.y, 1.0);
}
