// Progressive bending, fg/bg exaggeration and horizon curvature (docs/bending.md, the GLSL given there, verbatim in
// its arithmetic): included as <berann_bending> by the terrain vertex shader and the bent-position readback pass.
// Keep the Taylor polynomials: GLSL lets the built-in sin/cos be imprecise (SwiftShader's are off by up to 2e-4,
// metres at a height of 7 km).
uniform sampler2D uBendTable;      // samples×1 RGBA32F: (U, Z, θ, θ′) per row
uniform int   uBendEnabled;        // 0: identity, skip
uniform vec2  uBendAxis;
uniform vec2  uBendAcross;
uniform float uBendSMin;
uniform float uBendTMid;
uniform float uBendLength;
uniform float uBendBase;
uniform float uBendStep;
uniform int   uBendSamples;
uniform vec2  uBendExaggeration;   // (foreground, background)
uniform float uBendHorizonK;       // 1/(2R), 0 without horizon

vec4 bendRow(int k) { return texelFetch(uBendTable, ivec2(k, 0), 0); }

vec2 bendSinCosm1(float x) {
  float x2 = x * x;
  float s = x * (1.0 + x2 * (-1.0 / 6.0 + x2 * (1.0 / 120.0 + x2 * (-1.0 / 5040.0
              + x2 * (1.0 / 362880.0 + x2 * (-1.0 / 39916800.0))))));
  float cm1 = x2 * (-0.5 + x2 * (1.0 / 24.0 + x2 * (-1.0 / 720.0 + x2 * (1.0 / 40320.0
              + x2 * (-1.0 / 3628800.0 + x2 * (1.0 / 479001600.0))))));
  return vec2(s, cm1);
}

vec3 bendBase(float s) {
  if (s <= 0.0 || s >= uBendLength) {
    bool front = s <= 0.0;
    vec4 r = bendRow(front ? 0 : uBendSamples - 1);
    float ds = front ? s : s - uBendLength;
    vec2 sc = bendSinCosm1(r.z);
    return vec3(r.x + sc.y * ds, r.y + sc.x * ds, r.z);
  }
  float x = s / uBendStep;
  int k = min(int(floor(x)), uBendSamples - 2);
  float u = x - float(k), h = uBendStep;
  vec4 a = bendRow(k), b = bendRow(k + 1);
  vec2 ma = bendSinCosm1(a.z).yx, mb = bendSinCosm1(b.z).yx;
  float u2 = u * u, u3 = u2 * u;
  float h00 = 2.0 * u3 - 3.0 * u2 + 1.0, h10 = (u3 - 2.0 * u2 + u) * h;
  float h01 = -2.0 * u3 + 3.0 * u2,      h11 = (u3 - u2) * h;
  vec2 UZ = h00 * a.xy + h10 * ma + h01 * b.xy + h11 * mb;
  float th = h00 * a.z + h10 * a.w + h01 * b.z + h11 * b.w;
  return vec3(UZ, th);
}

// v: model-space position AFTER the local deformation.
vec3 bend(vec3 v) {
  if (uBendEnabled == 0) return v;
  float s = dot(v.xy, uBendAxis) - uBendSMin;
  float t = dot(v.xy, uBendAcross) - uBendTMid;
  float h = v.z - uBendBase;
  vec3 B = bendBase(s);
  float u = clamp(s / uBendLength, 0.0, 1.0);
  float H = h * mix(uBendExaggeration.x, uBendExaggeration.y, u) - u * t * t * uBendHorizonK;
  vec2 sc = bendSinCosm1(B.z);
  float dAlong = B.x - sc.x * H;
  float dUp = B.y + sc.y * H + (H - h);
  return vec3(v.xy + uBendAxis * dAlong, v.z + dUp);
}

// The normal of the bent surface from the flat one: the images of two tangents (finite differences of bend over
// BEND_NORMAL_STEP metres, far above float32's millimetres at these magnitudes), crossed in the same order so the
// normal keeps its side.
const float BEND_NORMAL_STEP = 25.0;
vec3 bendNormal(vec3 v, vec3 bent, vec3 n) {
  if (uBendEnabled == 0) return n;
  vec3 ref = abs(n.z) < 0.9 ? vec3(0.0, 0.0, 1.0) : vec3(1.0, 0.0, 0.0);
  vec3 t1 = normalize(cross(n, ref));
  vec3 t2 = cross(n, t1);
  vec3 a = bend(v + BEND_NORMAL_STEP * t1) - bent;
  vec3 b = bend(v + BEND_NORMAL_STEP * t2) - bent;
  return normalize(cross(a, b));
}
