// The reference's weight(d2, e, R) for four distances at once (vec4 lanes), shared by the deformation and increment
// passes (included as <berann_weights>). Needs uRadius, uExponent, uMlsExponent and the defines
// HAS_INFLUENCE_RADIUS, EXPONENT_IS_TWO, MLS_EXPONENT_IS_TWO.
//
// Normalised weights. At the exponents the UI allows (t, 2α up to 20) a weight 1/dᵉ overflows float32 within
// millimetres of a handle and underflows beyond a few hundred metres, so the shader never forms a weight alone: it
// forms the weight's LEVEL λ = log2 of its base (base = 1/d, or (R − d)₊/d with an influence radius: the reference's
// (R − d)₊/(R·d) times R, so that the implicit counterweight's base R⁻¹ becomes 1 and its level 0), and expresses
// every weight in units of a reference weight of level Λ: w/w_Λ = 2^(e(λ − Λ)). Ratios of weights are all the
// deformation needs, so the units cancel; the callers choose Λ = the largest level seen (weights ≤ 1, the largest
// exactly 1) and rescale the sums when it rises.
//
// The plain variant (e = 2, no radius: the default) needs none of this: 1/d² stays within float32 for every distance
// between the coincidence threshold and 10¹⁹ m, and the level is the weight itself (PLAIN_T / PLAIN_M = 1).

#if EXPONENT_IS_TWO && !HAS_INFLUENCE_RADIUS
#define PLAIN_T 1
#else
#define PLAIN_T 0
#endif
#if MLS_EXPONENT_IS_TWO && !HAS_INFLUENCE_RADIUS
#define PLAIN_M 1
#else
#define PLAIN_M 0
#endif

// The level of a weight that is 0 (beyond reach, coincident, masked) and the level the running maxima start from:
// NO_WEIGHT < NO_LEVEL, so 2^(e(NO_WEIGHT − Λ)) = 0 for every Λ ≥ NO_LEVEL, and a first real level replaces NO_LEVEL.
#define NO_WEIGHT -2e20
#define NO_LEVEL -1e20
// A log2 weight sum that stands for a sum of 0 (state texture, increments).
#define NO_SUM -1e30

// log2 of the base: −½·log2(d²) globally; log2((R − d)₊/d) with an influence radius (NO_WEIGHT beyond reach).
// d2 > 0 (the callers replace coincident lanes by NO_WEIGHT).
vec4 baseLevel(vec4 d2) {
#if HAS_INFLUENCE_RADIUS
  vec4 d = sqrt(d2);
  vec4 s = max(uRadius - d, 0.0) / d;
  return mix(vec4(NO_WEIGHT), log2(max(s, 1e-37)), greaterThan(s, vec4(0.0)));
#else
  return -0.5 * log2(d2);
#endif
}

// The level of the IDW weight (exponent t) at squared distance d2, NO_WEIGHT where `none`. In the plain variant the
// level is the weight 1/d² itself (same order, and exact).
vec4 levelT(vec4 d2, bvec4 none) {
#if PLAIN_T
  return mix(1.0 / d2, vec4(NO_WEIGHT), none);
#else
  return mix(baseLevel(d2), vec4(NO_WEIGHT), none);
#endif
}

// The level of the MLS weight mᵢ (eq. 3, exponent 2α) at squared plane distance d2, NO_WEIGHT where `none`.
vec4 levelM(vec4 d2, bvec4 none) {
#if PLAIN_M
  return mix(1.0 / d2, vec4(NO_WEIGHT), none);
#else
  return mix(baseLevel(d2), vec4(NO_WEIGHT), none);
#endif
}

// Online rescaling of IDW sums kept in units of their largest level L so far: a new weight of level l raises L where
// l > L, and there the old sums shrink by `keep` and the new weight is 1; elsewhere it is 2^(t(l − L)) and keep = 1.
// The caller updates each sum as s = s·keep + w·value.
void addLevel(vec4 l, inout vec4 L, out vec4 w, out vec4 keep) {
  vec4 x = exp2(-uExponent * abs(l - L));
  bvec4 rises = greaterThan(l, L);
  keep = mix(vec4(1.0), x, rises);
  w = mix(x, vec4(1.0), rises);
  L = max(L, l);
}

// The MLS weight of level l in units of the weight of level L (scaled), or the weight itself (plain; 0 for NO_WEIGHT).
vec4 relM(vec4 l, vec4 L) {
#if PLAIN_M
  return max(l, 0.0);
#else
  return exp2(uMlsExponent * (l - L));
#endif
}

// log2 of the IDW weight (R-scaled as above) at squared distance d2 > 0, for the increments: the state texture keeps
// log2 of the weight sums, which float32 holds at every exponent.
float logWeightT(float d2) {
#if PLAIN_T
  return -log2(d2);
#else
  return uExponent * baseLevel(vec4(d2)).x;
#endif
}
