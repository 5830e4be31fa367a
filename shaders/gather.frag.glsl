// Interleaves the four block textures of the deformation pass (vertex 4b + k of a row is texel b of target k) into
// the displacement texture, one texel per grid vertex.
precision highp float;
precision highp int;
precision highp sampler2D;

uniform sampler2D uBlock0;
uniform sampler2D uBlock1;
uniform sampler2D uBlock2;
uniform sampler2D uBlock3;

out vec4 outDisplacement;

void main() {
  ivec2 c = ivec2(gl_FragCoord.xy);
  ivec2 b = ivec2(c.x / 4, c.y);
  int k = c.x - b.x * 4;
  if (k == 0) outDisplacement = texelFetch(uBlock0, b, 0);
  else if (k == 1) outDisplacement = texelFetch(uBlock1, b, 0);
  else if (k == 2) outDisplacement = texelFetch(uBlock2, b, 0);
  else outDisplacement = texelFetch(uBlock3, b, 0);
}
