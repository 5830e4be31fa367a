// The reference's weight(d2, e, R) for four distances at once (vec4 lanes), shared by the deformation and increment
// passes (included as <berann_weights>). Needs uRadius, uExponent, uMlsExponent and the defines
// HAS_INFLUENCE_RADIUS, EXPONENT_IS_TWO, MLS_EXPONENT_IS_TWO.
// (R − d)₊ / d: the localised Shepard base (Franke & Nielson) before the exponent, times R. The reference's base is
// (R − d)₊ / (R·d); scaling every weight and the counterweight by Rᵉ leaves all ratios unchanged and keeps the sums
// of the MLS pass far from float32's underflow (weights of 1e-30 occur near the radius).
vec4 reach(vec4 d2) {
  vec4 d = sqrt(d2);
  return max(uRadius - d, 0.0) / d;
}

vec4 powPositive(vec4 s, float e) {
  return mix(vec4(0.0), pow(max(s, 1e-30), vec4(e)), greaterThan(s, vec4(0.0)));
}

// reference.ts weight(d2, t, R); infinite at d2 = 0, where the callers select the coincidence instead.
vec4 weightT(vec4 d2) {
#if HAS_INFLUENCE_RADIUS
  vec4 s = reach(d2);
  #if EXPONENT_IS_TWO
  return s * s;
  #else
  return powPositive(s, uExponent);
  #endif
#else
  #if EXPONENT_IS_TWO
  return 1.0 / d2;
  #else
  return pow(d2, vec4(-0.5 * uExponent));
  #endif
#endif
}

// reference.ts weight(d2, 2α, R): the MLS weights mᵢ (eq. 3)
vec4 weightM(vec4 d2) {
#if HAS_INFLUENCE_RADIUS
  vec4 s = reach(d2);
  #if MLS_EXPONENT_IS_TWO
  return s * s;
  #else
  return powPositive(s, uMlsExponent);
  #endif
#else
  #if MLS_EXPONENT_IS_TWO
  return 1.0 / d2;
  #else
  return pow(d2, vec4(-0.5 * uMlsExponent));
  #endif
#endif
}

