// The rigid-MLS displacement f(v) − v (eqs. 2–6) from its weighted sums, for four vertices at once (vec4 lanes),
// shared by the deformation pass and the MLS drag increment (included as <berann_mls>, after <berann_weights>), so
// that both form the displacement from the sums in exactly one way. Needs uMlsExponent and the defines of
// <berann_weights>.
//
// The sums are taken about o, the position of the handle k with the largest weight, over the non-vertical handles
// other than k, in units of the SECOND largest weight (level L2; k's level is L1):
//   Wr = Σm, P = Σm(p − o), U = Σm·u, A = Σm|p − o|² + Σm(p − o)·u, C = Σm(p − o)×u.
// Handle k (p − o = 0) adds only its weight 1/γ to W and u_k/γ to U, γ = (weight of level L2)/(k's weight) ∈ [0, 1].
// U, A and C are linear in the other handles' u, so a drag that moves only targets changes them by m·(its terms of
// Δu) (shaders/mls-increment.frag.glsl); Wr, P and the levels depend on the positions p only.
// eo = o − v, uk = u_k. Zero where no handle is in reach (L1 is NO_LEVEL).
void mlsRigid(vec4 L1, vec4 L2, vec4 Wr, vec4 Px, vec4 Py, vec4 Ux, vec4 Uy, vec4 A, vec4 C,
              vec4 eox, vec4 eoy, vec4 ukx, vec4 uky, out vec4 dx, out vec4 dy) {
  bvec4 any = greaterThan(L1, vec4(0.5 * NO_LEVEL)); // some handle in reach
  // γ = (weight of level L2)/(k's weight): W = (1 + γ·Wr)/γ in these units.
#if PLAIN_M
  vec4 gamma = 1.0 / mix(vec4(1.0), L1, any);
#else
  vec4 gamma = exp2(uMlsExponent * (L2 - L1));
#endif
  vec4 den = 1.0 + gamma * Wr;
  // p* − o = P/W and u* = q* − p* = U/W (eq. 4)
  vec4 pbx = gamma * Px / den, pby = gamma * Py / den;
  vec4 ubx = (ukx + gamma * Ux) / den, uby = (uky + gamma * Uy) / den;
  // a = Σm p̂·q̂, b = Σm p̂×q̂ with p̂ = p − p*, q̂ = q − q* = p̂ + (u − u*) (the weighted Procrustes angle, eqs. 5–6),
  // expanded about o: a = S − P·(P/W) + D − P·(U/W) = A − P·(p* − o + u*), b = C − P×(U/W) (k's terms vanish: its
  // p − o = 0).
  vec4 a = A - (Px * (pbx + ubx) + Py * (pby + uby));
  vec4 b = C - (Px * uby - Py * ubx);
  // |(a, b)| without squaring tiny numbers (a² underflows float32 for a < 1e-19).
  vec4 big = max(abs(a), abs(b));
  vec4 bigs = mix(vec4(1.0), big, greaterThan(big, vec4(0.0)));
  vec4 n = big * sqrt((a / bigs) * (a / bigs) + (b / bigs) * (b / bigs));
  // With one handle in reach Wr = P = A − U-terms = C = 0 exactly, so n = 0: no rotation (the reference's σ = 0).
  bvec4 turns = greaterThan(n, vec4(0.0));
  vec4 ns = mix(vec4(1.0), n, turns);
  // cos θ − 1 without cancellation for small angles; θ = 0 where a = b = 0, as in the reference.
  vec4 cosm1 = mix(a / ns - 1.0, -(b * b) / (ns * (ns + a)), greaterThanEqual(a, vec4(0.0)));
  cosm1 = mix(vec4(0.0), cosm1, turns);
  vec4 sinT = mix(vec4(0.0), b / ns, turns);
#if HAS_INFLUENCE_RADIUS
  // The counterweight (level 0) in units of level L2, and relative to k's weight (clamped: 2^126 is already
  // "everything"; exp2 of more would be infinite).
  vec4 w0 = exp2(min(-uMlsExponent * L2, 126.0));
  vec4 w0k = exp2(min(-uMlsExponent * L1, 126.0));
  // The rotation's share σ = (W − m_max)/(W − m_max + w₀) (reference.ts rotationShare): W − m_max = Wr here.
  vec4 share = Wr / (Wr + w0);
  cosm1 *= share;
  sinT *= share;
  // The translation's blend W/(W + w₀) = 1/(1 + w₀/W), w₀/W = (w₀/m_k)/(1 + γ·Wr).
  vec4 blend = 1.0 / (1.0 + w0k / den);
#else
  vec4 blend = vec4(1.0);
#endif
  // f(v) − v = σ(R(θ) − I)(v − p*) + u*, then blended with the counterweight.
  vec4 rx0 = -eox - pbx, ry0 = -eoy - pby; // v − p* = (v − o) − (p* − o)
  vec4 mx = (cosm1 * rx0 - sinT * ry0 + ubx) * blend;
  vec4 my = (sinT * rx0 + cosm1 * ry0 + uby) * blend;
  dx = mix(vec4(0.0), mx, any);
  dy = mix(vec4(0.0), my, any);
}
