// One triangle that covers the whole render target: every fragment is one grid vertex (one texel).
precision highp float;

in vec3 position;

void main() {
  gl_Position = vec4(position.xy, 0.0, 1.0);
}
