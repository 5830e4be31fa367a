// Sums the fold flags (surface texture, w) of one BLOCK×BLOCK tile of grid cells per fragment, so that the folded
// area can be read back as a few thousand numbers instead of the whole surface texture.
// Defines: BLOCK.
precision highp float;
precision highp int;
precision highp sampler2D;

uniform sampler2D uSurface;
uniform ivec2 uSize;

out vec4 outCount;

void main() {
  ivec2 base = ivec2(gl_FragCoord.xy) * BLOCK;
  float n = 0.0;
  for (int j = 0; j < BLOCK; j++) {
    for (int i = 0; i < BLOCK; i++) {
      ivec2 c = base + ivec2(i, j);
      if (c.x < uSize.x && c.y < uSize.y) n += texelFetch(uSurface, c, 0).w;
    }
  }
  outCount = vec4(n, 0.0, 0.0, 1.0);
}
