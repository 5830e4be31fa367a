// The deformation of every grid vertex, evaluated once per edit into the displacement texture (RGBA32F, one texel per
// grid vertex: dx, dy, dz in metres of model space, w = 1 where the DEM has data, 0 where it has none).
// This mirrors src/core/deformation/reference.ts (displacementAt) term by term; docs/rendering.md explains the two
// places where the algebra is rearranged for float32 (displacements u = q − p are stored, and the MLS sums are
// accumulated in one loop relative to v). Constants arrive as #defines from src/core/deformation/constants.ts.
//
// Defines: COINCIDENCE_EPS2, KIND_VERTICAL, KIND_RADIAL, NODATA_LIMIT, METHOD_MLS (0/1), HAS_INFLUENCE_RADIUS (0/1),
//          EXPONENT_IS_TWO (0/1), MLS_EXPONENT_IS_TWO (0/1).
precision highp float;
precision highp int;
precision highp sampler2D;

uniform sampler2D uElevation;      // R32F, elevations; below NODATA_LIMIT where the DEM has no data
uniform sampler2D uControlPoints;  // RGBA32F, column i = handle i; row 0: p.xyz, kind; row 1: (q − p).xyz, radius;
                                   // row 2: strength, 0, 0, 0
uniform int uCount;                // number of handles (columns)
uniform vec2 uGridOrigin;          // model (x, y) of grid vertex (0, 0)
uniform vec2 uGridColAxis;         // model (x, y) step per column
uniform vec2 uGridRowAxis;         // model (x, y) step per row
uniform float uExponent;           // IDW exponent t
uniform float uMlsExponent;        // MLS weight exponent 2α
uniform float uRadius;             // influence radius R (HAS_INFLUENCE_RADIUS only)
uniform float uCounterweight;      // implicit counterweight R^−t (0 without R)
uniform float uMlsCounterweight;   // implicit counterweight R^−2α (0 without R)

out vec4 outDisplacement;

// (R − d)₊ / (R·d): the localised Shepard base (Franke & Nielson) before the exponent.
float reach(float d2) {
  float d = sqrt(d2);
  return max(uRadius - d, 0.0) / (uRadius * d);
}

// reference.ts weight(d2, t, R)
float weightT(float d2) {
#if HAS_INFLUENCE_RADIUS
  float s = reach(d2);
  #if EXPONENT_IS_TWO
  return s * s;
  #else
  return s > 0.0 ? pow(s, uExponent) : 0.0;
  #endif
#else
  #if EXPONENT_IS_TWO
  return 1.0 / d2;
  #else
  return pow(d2, -0.5 * uExponent);
  #endif
#endif
}

// reference.ts weight(d2, 2α, R): the MLS weights mᵢ (eq. 3)
float weightM(float d2) {
#if HAS_INFLUENCE_RADIUS
  float s = reach(d2);
  #if MLS_EXPONENT_IS_TWO
  return s * s;
  #else
  return s > 0.0 ? pow(s, uMlsExponent) : 0.0;
  #endif
#else
  #if MLS_EXPONENT_IS_TWO
  return 1.0 / d2;
  #else
  return pow(d2, -0.5 * uMlsExponent);
  #endif
#endif
}

float cross2(vec2 a, vec2 b) { return a.x * b.y - a.y * b.x; }

// reference.ts radialField: (v − c)·k·(1 − u²)² for u = |v − c|/radius < 1; fromCentre = v − c.
vec2 radialField(vec2 fromCentre, float radius, float k) {
  if (radius <= 0.0) return vec2(0.0);
  float s = max(1.0 - dot(fromCentre, fromCentre) / (radius * radius), 0.0);
  return fromCentre * (k * s * s);
}

void main() {
  ivec2 cell = ivec2(gl_FragCoord.xy);
  float z = texelFetch(uElevation, cell, 0).r;
  if (z < NODATA_LIMIT) { outDisplacement = vec4(0.0); return; }
  vec3 v = vec3(uGridOrigin + float(cell.x) * uGridColAxis + float(cell.y) * uGridRowAxis, z);

  // dz: IDW over all handles (3D distances). A coincident handle decides alone (the first one, as in the reference).
  float wz = uCounterweight, sz = 0.0;
  bool hitZ = false; float cz = 0.0;
  // dx, dy: over the non-vertical handles only.
  bool hitH = false; vec2 ch = vec2(0.0);
#if METHOD_MLS
  // Rigid MLS sums relative to v: W = Σm, P = Σm(p − v), U = Σm·u, S = Σm|p − v|², D = Σm(p − v)·u, C = Σm(p − v)×u.
  float W = 0.0, S = 0.0, D = 0.0, C = 0.0;
  vec2 P = vec2(0.0), U = vec2(0.0);
#else
  float wh = uCounterweight; vec2 sh = vec2(0.0);
#endif
  vec2 radial = vec2(0.0);

  for (int i = 0; i < uCount; i++) {
    vec4 pk = texelFetch(uControlPoints, ivec2(i, 0), 0);
    vec4 ur = texelFetch(uControlPoints, ivec2(i, 1), 0);
    vec3 e = pk.xyz - v;
    float d2 = dot(e, e);
    bool coincident = d2 < COINCIDENCE_EPS2;
    float w = coincident ? 0.0 : weightT(d2);
    bool horizontal = pk.w != KIND_VERTICAL;
    if (coincident && !hitZ) { hitZ = true; cz = ur.z; }
    wz += w;
    sz += w * ur.z;
#if METHOD_MLS
    float d2p = dot(e.xy, e.xy);
    bool coincidentPlane = d2p < COINCIDENCE_EPS2;
    if (coincidentPlane && horizontal && !hitH) { hitH = true; ch = ur.xy; }
    float m = (coincidentPlane || !horizontal) ? 0.0 : weightM(d2p);
    W += m;
    P += m * e.xy;
    U += m * ur.xy;
    S += m * d2p;
    D += m * dot(e.xy, ur.xy);
    C += m * cross2(e.xy, ur.xy);
#else
    if (coincident && horizontal && !hitH) { hitH = true; ch = ur.xy; }
    float wH = horizontal ? w : 0.0;
    wh += wH;
    sh += wH * ur.xy;
#endif
    if (pk.w == KIND_RADIAL) {
      float k = texelFetch(uControlPoints, ivec2(i, 2), 0).x;
      radial += radialField(-e.xy, ur.w, k);
    }
  }

  vec2 dxy = vec2(0.0);
#if METHOD_MLS
  if (hitH) {
    dxy = ch;
  } else if (W > 0.0) {
    // p* − v and u* = q* − p* (eq. 4); a, b: the Procrustes sums of p̂ᵢ·q̂ᵢ and p̂ᵢ×q̂ᵢ, expanded about the centroids.
    vec2 pbar = P / W;
    vec2 ubar = U / W;
    float a = (S - dot(P, pbar)) + (D - dot(pbar, U));
    float b = C - cross2(pbar, U);
    float n = length(vec2(a, b));
    // cos θ − 1 without cancellation for small angles.
    float cosm1 = n > 0.0 ? (a >= 0.0 ? -(b * b) / (n * (n + a)) : a / n - 1.0) : 0.0;
    float sinT = n > 0.0 ? b / n : 0.0;
    // f(v) − v = R(θ)(v − p*) + q* − v = (R(θ) − I)(v − p*) + u*
    vec2 r = -pbar;
    vec2 f = vec2(cosm1 * r.x - sinT * r.y, sinT * r.x + cosm1 * r.y) + ubar;
    dxy = f * (W / (W + uMlsCounterweight));
  }
#else
  dxy = hitH ? ch : (wh > 0.0 ? sh / wh : vec2(0.0));
#endif
  float dz = hitZ ? cz : (wz > 0.0 ? sz / wz : 0.0);
  outDisplacement = vec4(dxy + radial, dz, 1.0);
}
