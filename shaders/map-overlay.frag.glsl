// Map-view overlays drawn over the terrain (no depth test), one pass each of the terrain's tiles:
//   MODE_CONTOURS: the ORIGINAL terrain's contour lines (the vertex shader runs with uOriginal = 1), so the map shows
//                  where the landforms were before the deformation moved them;
//   MODE_FOLDS:    the folded cells of the deformed terrain in red, also where other terrain now covers them.
// Defines: MODE_CONTOURS, MODE_FOLDS (0/1).
precision highp float;
precision highp int;
precision highp sampler2D;

in vec3 vNormal;
in float vValid;
in float vElevation;
in vec2 vUv;
in vec2 vGrid;

uniform sampler2D uSurface;
uniform vec2 uGridSize;
uniform float uContourInterval;  // metres between contours

out vec4 fragColor;

void main() {
  if (vValid < 0.999) discard;
#if MODE_CONTOURS
  // Distance to the nearest contour in units of the contour interval, and a line about 1.2 pixels wide.
  float f = vElevation / uContourInterval;
  float d = abs(fract(f + 0.5) - 0.5) / max(fwidth(f), 1e-6);
  float line = 1.0 - smoothstep(0.6, 1.3, d);
  if (line < 0.02) discard;
  fragColor = vec4(0.08, 0.10, 0.28, 0.75 * line);
#elif MODE_FOLDS
  ivec2 cell = clamp(ivec2(floor(vGrid)), ivec2(0), ivec2(uGridSize) - 2);
  if (texelFetch(uSurface, cell, 0).w < 0.5) discard;
  fragColor = vec4(0.93, 0.05, 0.05, 0.85);
#else
  discard;
#endif
}
