// SPDX-License-Identifier: Apache-2.0
// The two-vertex composite map light -> x1 (T1) -> x2 (T2's plane) -> receiver plane as a
// function of T1's barycentrics (u1, v1), in homogeneous form (ALGORITHM-two-bounce §1),
// generic over the scalar: math::Interval or math::Taylor1 (ranges on a box) and
// solve::detail::Dual of either (values AND (u1, v1)-derivatives enclosed on a box).
// Every constant vector enters only through products with exact doubles, so each result
// encloses the exact value (outward rounding); no square root is approximated.
#pragma once

#include <algorithm>
#include "common/bounds/chain_polynomials.h"

#include "common/geometry/receiver.h"
#include "common/math/taylor1.h"
#include "common/solve/solve_math.h"

namespace caustics::bounds::pair_detail {

using solve::detail::V3;

// The orientation of one pass: per vertex R (mirror) or T with the side fixed (entering:
// the incident ray on the shading-normal side, eta = 1 / ior; exiting: eta = ior).
struct VertexPass {
    bool refract = false;
    double sign = 1.0;  // m = sign * n: the normal on the incident side (T)
    double eta = 1.0;   // relative index of refraction (T)
};

struct PairSetup {
    SpecularTriangle first, second;
    Vec3 light{0.0};
    geometry::Receiver receiver;
    VertexPass v1, v2;
    bool receiver_one_sided = false;  // light must arrive on the front (eu x ev) side
};

// The quantities of one point / box. Each sign is > 0 at every admissible point of the
// pass (ALGORITHM-two-bounce §1.4 and CONTRACT "Admissible vertex"):
//   R:  -(n . d_in) (front side of the shading normal), -(g . d_in)(g . n) (geometric
//       side consistent, as single-bounce R);
//   T:  -(m . d_in) (the incident side is the pass's side), beta (no TIR);
//   tau1 > 0 and tau2 > 0 (the next surface ahead), the receiver's front side if
//   one-sided. (u2, v2) in T2 and (u3, v3) in [0, 1]^2 are tested on their own.
inline constexpr int k_max_signs = 7;

template <class S>
struct PairValues {
    S u2{}, v2{}, w2{};  // w2 = 1 - u2 - v2
    S u2_hat{}, v2_hat{}, k2{};  // u2 = u2_hat / k2, v2 = v2_hat / k2 (Cramer, §1.2)
    S u3{}, v3{};
    S u3_num{}, v3_num{}, k3{};  // u3 = u3_num / k3, v3 = v3_num / k3
    S sign[k_max_signs]{};
    int sign_count = 0;
    // True when clamp_to_second replaced an unbounded (u2, v2) model (box models only):
    // every value is then an enclosure over the box's ADMISSIBLE points only (no
    // injectivity certificate from this evaluation).
    bool clamped = false;
};

// (u2, v2) of an admissible point lie in T2, within this barycentric slack.
inline constexpr double k_second_slack = 1e-9;

// Points: unchanged (the solver-style evaluation of a point).
inline void clamp_to_second(double&, bool*) {}
inline void clamp_to_second(solve::detail::Dual<double>&, bool*) {}
// Box models: where the model of u2 (or v2) is unbounded (d1 nearly parallel to T2's
// plane somewhere in the box), the value is replaced by the constant model of
// [-slack, 1 + slack], which holds every admissible value; the derivatives are kept
// (unbounded; see `clamped`). Bounded models are left alone.
inline void clamp_to_second(solve::detail::Dual<math::Taylor1>& x, bool* clamped) {
    const math::Interval r = math::range(x.v);
    if (r.is_empty() || (std::isfinite(r.lower()) && std::isfinite(r.upper())))
        return;
    *clamped = true;
    const double lo = -k_second_slack, hi = 1.0 + k_second_slack, c = 0.5;
    x.v = math::Taylor1{c, 0.0, 0.0, math::next_up(std::max(hi - c, c - lo)), false};
}

template <class S>
V3<S> minus(const V3<S>& a, const Vec3& c) {
    return {a.x + (-c.x), a.y + (-c.y), a.z + (-c.z)};
}
template <class S>
V3<S> plus(const Vec3& c, const V3<S>& a) {
    return {a.x + c.x, a.y + c.y, a.z + c.z};
}
// a x c for a constant vector c.
template <class S>
V3<S> cross_c(const V3<S>& a, const Vec3& c) {
    return {a.y * c.z - a.z * c.y, a.z * c.x - a.x * c.z, a.x * c.y - a.y * c.x};
}
// (a x b) . c = a . (b x c) for constants b, c (exact: b x c is never rounded).
template <class S>
S triple_c(const V3<S>& a, const Vec3& b, const Vec3& c) {
    return solve::detail::dot(cross_c(a, b), c);
}
template <class S>
V3<S> times(const V3<S>& a, const S& k) {
    return {a.x * k, a.y * k, a.z * k};
}
template <class S>
V3<S> times(const V3<S>& a, double k) {
    return {a.x * k, a.y * k, a.z * k};
}

// One specular vertex in homogeneous form: the outgoing direction for the incident
// direction d (any positive scale), normal n (unnormalized), triangle edges e1, e2.
//   R: d_out = (n.n) d - 2 (n.d) n                        (scale |n|^2)
//   T: m = sign n, beta = (m.m)(d.d) - eta^2 [(m.m)(d.d) - (m.d)^2],
//      d_out = eta [(m.m) d - (m.d) m] - sqrt(beta) m     (scale |m|^2 |d|)
// (§1.1, §1.2; beta = cos^2(theta_t) |m|^2 |d|^2, beta < 0 is total internal reflection).
template <class S>
V3<S> scatter(const VertexPass& pass, const V3<S>& d, const V3<S>& n, const Vec3& e1,
              const Vec3& e2, PairValues<S>* out) {
    using solve::detail::dot;
    if (!pass.refract) {
        const S nn = dot(n, n), nd = dot(n, d);
        out->sign[out->sign_count++] = -nd;
        out->sign[out->sign_count++] = -(triple_c(d, e1, e2) * triple_c(n, e1, e2));
        return times(d, nn) - times(n, nd * 2.0);
    }
    const V3<S> m = times(n, pass.sign);
    const S mm = dot(m, m), md = dot(m, d), dd = dot(d, d);
    const S mm_dd = mm * dd;
    const S beta = mm_dd - (mm_dd - md * md) * (pass.eta * pass.eta);
    out->sign[out->sign_count++] = -md;
    out->sign[out->sign_count++] = beta;
    using solve::detail::root;
    return times(times(d, mm) - times(m, md), pass.eta) - times(m, root(beta));
}

// Evaluates the composite map at (u, v) (points or boxes of T1's barycentrics).
template <class S>
PairValues<S> evaluate_pair(const PairSetup& p, const S& u, const S& v) {
    using solve::detail::affine;
    using solve::detail::dot;
    PairValues<S> out;
    const SpecularTriangle& t1 = p.first;
    const SpecularTriangle& t2 = p.second;
    const V3<S> x1 = affine(t1.p0, t1.e1, t1.e2, u, v);
    const V3<S> n1 = affine(t1.n0, t1.dn1, t1.dn2, u, v);
    const V3<S> d0 = minus(x1, p.light);
    const V3<S> d1 = scatter(p.v1, d0, n1, t1.e1, t1.e2, &out);
    // Line x1 + tau1 d1 against T2's plane (Cramer, §1.2), q = x1 - P20:
    //   k2 = (d1 x E2) . E1, u2 = (d1 x E2) . q / k2, v2 = (q x E1) . d1 / k2,
    //   tau1 = -(q . G2) / (d1 . G2), G2 = E1 x E2.
    const V3<S> q = minus(x1, t2.p0);
    const V3<S> a = cross_c(d1, t2.e2);
    const S k2 = dot(a, t2.e1);
    out.k2 = k2;
    out.u2_hat = dot(a, q);
    out.v2_hat = dot(cross_c(q, t2.e1), d1);
    out.u2 = out.u2_hat / k2;
    out.v2 = out.v2_hat / k2;
    clamp_to_second(out.u2, &out.clamped);
    clamp_to_second(out.v2, &out.clamped);
    out.w2 = 1.0 - (out.u2 + out.v2);
    out.sign[out.sign_count++] = -(triple_c(q, t2.e1, t2.e2) * triple_c(d1, t2.e1, t2.e2));
    const V3<S> x2 = affine(t2.p0, t2.e1, t2.e2, out.u2, out.v2);
    const V3<S> n2 = affine(t2.n0, t2.dn1, t2.dn2, out.u2, out.v2);
    const V3<S> d2 = scatter(p.v2, d1, n2, t2.e1, t2.e2, &out);
    // Receiver plane o + u3 eu + v3 ev, w = x2 - o: k3 = (d2 x ev) . eu,
    // u3 = (d2 x ev) . w / k3, v3 = (w x eu) . d2 / k3, tau2 = -(w . Gr) / (d2 . Gr).
    const geometry::Receiver& rc = p.receiver;
    const V3<S> w = minus(x2, rc.origin);
    const V3<S> b = cross_c(d2, rc.edge_v);
    out.k3 = dot(b, rc.edge_u);
    out.u3_num = dot(b, w);
    out.v3_num = dot(cross_c(w, rc.edge_u), d2);
    out.u3 = out.u3_num / out.k3;
    out.v3 = out.v3_num / out.k3;
    const S d2_gr = triple_c(d2, rc.edge_u, rc.edge_v);
    out.sign[out.sign_count++] = -(triple_c(w, rc.edge_u, rc.edge_v) * d2_gr);
    if (p.receiver_one_sided)
        out.sign[out.sign_count++] = -d2_gr;
    return out;
}

}  // namespace caustics::bounds::pair_detail
