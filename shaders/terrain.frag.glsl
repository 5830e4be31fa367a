// Hypsometric tint, blue below sea level (or the draped image) with a hillshade from the deformed normals; fold-over cells in red.
// Defines: HAS_DRAPE (0/1), SHOW_FOLDS (0/1).
precision highp float;
precision highp int;
precision highp sampler2D;

in vec3 vNormal;
in float vValid;
in float vElevation;
in vec2 vUv;
in vec2 vGrid;

uniform sampler2D uDrape;
uniform sampler2D uSurface;
uniform vec2 uGridSize;
uniform vec2 uElevationRange;   // min, max of the DEM
uniform vec3 uLight;            // unit vector towards the sun, model space
uniform float uOriginal;        // 1: the terrain before the deformation (no fold flags: it has none)

out vec4 fragColor;

// A classic atlas ramp: lowland green, yellow-brown hills, brown mountains, grey rock, snow.
vec3 hypsometric(float t) {
  const vec3 c0 = vec3(0.34, 0.55, 0.36);
  const vec3 c1 = vec3(0.62, 0.70, 0.45);
  const vec3 c2 = vec3(0.86, 0.80, 0.58);
  const vec3 c3 = vec3(0.70, 0.55, 0.40);
  const vec3 c4 = vec3(0.62, 0.60, 0.58);
  const vec3 c5 = vec3(0.97, 0.97, 0.98);
  t = clamp(t, 0.0, 1.0) * 5.0;
  if (t < 1.0) return mix(c0, c1, t);
  if (t < 2.0) return mix(c1, c2, t - 1.0);
  if (t < 3.0) return mix(c2, c3, t - 2.0);
  if (t < 4.0) return mix(c3, c4, t - 3.0);
  return mix(c4, c5, t - 4.0);
}

// Below sea level (topo-bathymetric DEMs): light blue at the coast to deep blue at the DEM's deepest point.
vec3 bathymetric(float t) {
  return mix(vec3(0.70, 0.84, 0.94), vec3(0.12, 0.27, 0.56), clamp(t, 0.0, 1.0));
}

void main() {
  if (vValid < 0.999) discard; // a triangle with a nodata corner (a void left empty): not drawn
  vec3 n = normalize(vNormal);
  float shade = max(dot(n, uLight), 0.0);
#if HAS_DRAPE
  vec3 base = texture(uDrape, vUv).rgb;
#else
  // Land runs the atlas ramp from sea level (or the DEM's lowest point, if higher) to its highest; below 0 m is sea.
  float land = max(uElevationRange.x, 0.0);
  float span = max(uElevationRange.y - land, 1.0);
  vec3 base = vElevation < 0.0 ? bathymetric(vElevation / min(uElevationRange.x, -1.0)) : hypsometric((vElevation - land) / span);
#endif
  vec3 colour = base * (0.3 + 0.85 * shade);
#if SHOW_FOLDS
  ivec2 cell = clamp(ivec2(floor(vGrid)), ivec2(0), ivec2(uGridSize) - 2);
  float fold = uOriginal > 0.5 ? 0.0 : texelFetch(uSurface, cell, 0).w;
  colour = mix(colour, vec3(0.93, 0.05, 0.05), 0.8 * fold);
#endif
  fragColor = vec4(colour, 1.0);
}
