// SPDX-License-Identifier: Apache-2.0
// The two-vertex chain, generic over the scalar: Dual<double> (points with derivatives),
// Dual<Interval> (boxes with derivative enclosures) and Interval (boxes, values only).
// Internal to two_vertex_map.cpp and two_vertex_solve.cpp.
#pragma once

#include <cmath>
#include <type_traits>

#include <glm/geometric.hpp>

#include "common/solve/solve_math.h"
#include "common/solve/two_vertex_map.h"

namespace caustics::solve::detail {

// The value part of a scalar (the scalar itself when it carries no derivatives).
inline double part(double a) { return a; }
inline const Interval& part(const Interval& a) { return a; }
template <class T>
const T& part(const Dual<T>& a) {
    return a.v;
}
// Cuts the value part to [0, inf) (intervals: the admissible values of a quantity that is
// >= 0 wherever the map is defined, e.g. cos^2 of a transmitted angle).
inline void keep_nonnegative(double&) {}
inline void keep_nonnegative(Interval& a) {
    a = math::intersect(a, Interval(0.0, std::numeric_limits<double>::infinity()));
}
template <class T>
void keep_nonnegative(Dual<T>& a) {
    keep_nonnegative(a.v);
}

template <class S>
S lift(double x);
template <>
inline Interval lift<Interval>(double x) {
    return Interval(x);
}
template <>
inline Dual<double> lift<Dual<double>>(double x) {
    return {x, 0.0, 0.0};
}
template <>
inline Dual<Interval> lift<Dual<Interval>>(double x) {
    return {Interval(x), Interval(0.0), Interval(0.0)};
}

template <class S>
V3<S> lift3(const Vec3& a) {
    return {lift<S>(a.x), lift<S>(a.y), lift<S>(a.z)};
}

template <class S>
constexpr bool k_is_point = std::is_same_v<S, Dual<double>>;

// Every intermediate of the chain at one (u1, v1) or box (sign quantities as in
// TwoVertexBoxImage). Homogeneous form (ALGORITHM-two-bounce §1.1-1.3): n1, n2 are the
// interpolated normals and d0, d1, d2 positive multiples of the unit directions, so no
// step normalizes (each normalization would widen interval enclosures again).
// A plane hit in homogeneous form: a = a_hat / kappa, b = b_hat / kappa,
// 1 - a - b = c_hat / kappa, tau = tau_hat / kappa.
template <class S>
struct Homogeneous {
    S a{}, b{}, c{}, tau{}, kappa{};
};

template <class S>
struct Chain {
    bool defined = true;  // points: every step defined; boxes: false = surely undefined
    TwoVertexBranch branch;
    double eta1 = 1.0, eta2 = 1.0;
    V3<S> x1, n1, d0, d1, x2, n2, d2;
    S r{}, light1{}, geo1{}, k1{}, u2{}, v2{}, w2{}, tau1{}, in2{}, geo2{}, k2{}, u3{}, v3{},
        tau2{}, facing{}, beta1{}, beta2{};
    // Cramer numerators and denominators (u2 = hat.a / kappa, ..., TwoVertexBoxImage).
    Homogeneous<S> hit2, hit3;
};

template <class S>
S norm2(const V3<S>& a) {
    return square(a.x) + square(a.y) + square(a.z);
}

inline bool finite(const Interval& x) {
    return !x.is_empty() && std::isfinite(x.lower()) && std::isfinite(x.upper());
}

// Centred (mean value) form of an intermediate: for q C^1 on the box X (finite derivative
// enclosures: every step is defined on X, since any singular step makes its derivative
// enclosure unbounded), q(X) in q(m) + q_u(X) (U - m_u) + q_v(X) (V - m_v) for the
// midpoint m in X. Intersecting the natural enclosure with it keeps an enclosure and
// stops the widening from compounding along the chain (values feed the later steps and
// their derivatives). span = {U - m_u, V - m_v}.
inline void tighten(Dual<Interval>& q, const Interval& at_mid, const Interval* span) {
    if (!finite(q.du) || !finite(q.dv) || !finite(at_mid))
        return;
    const Interval both = math::intersect(q.v, at_mid + q.du * span[0] + q.dv * span[1]);
    if (!both.is_empty())
        q.v = both;
}
inline void tighten(Dual<Interval>& a, Dual<Interval>& b, Dual<Interval>& c,
                    const V3<Interval>& m, const Interval* span) {
    tighten(a, m.x, span);
    tighten(b, m.y, span);
    tighten(c, m.z, span);
}

// Scattering of incident direction d (any positive length) at normal n (unnormalized),
// homogeneous: R  d' = (n . n) d - 2 (n . d) n;
// T  d' = eta [(n . n) d - (n . d) n] - s sqrt(beta) n, s = +1 entering (n on the
// incident side), -1 leaving, beta = (1 - eta^2)(n . n)(d . d) + eta^2 (n . d)^2
// (§1.1: the unit Snell form t = eta w + (eta c - sqrt(k)) m times |n|^2 |d|), k = beta /
// ((n . n)(d . d)) = cos^2 of the transmitted angle, k < 0 TIR. d' is a positive multiple
// of the unit outgoing direction.
template <class S>
V3<S> scatter(const V3<S>& d, const V3<S>& n, Event event, bool entering, double ior,
              double& eta, S& k, S& beta, bool& defined, const Interval* beta_mid = nullptr,
              const Interval* span = nullptr) {
    const S nn = norm2(n), dd = norm2(d), nd = dot(n, d);
    if constexpr (k_is_point<S>) {
        if (!(nn.v > 0.0) || !(dd.v > 0.0)) {
            defined = false;
            return d;
        }
    }
    if (event == Event::reflection) {
        eta = 1.0;
        k = lift<S>(1.0);
        return scale(d, nn) - scale(n, 2.0 * nd);
    }
    eta = entering ? 1.0 / ior : ior;
    const S nndd = nn * dd;
    beta = (1.0 - eta * eta) * nndd + (eta * eta) * square(nd);
    if constexpr (std::is_same_v<S, Dual<Interval>>) {
        // beta is a difference of two close terms near grazing exits: its natural
        // enclosure straddles 0 far too often (a spurious TIR boundary whose sqrt has an
        // unbounded derivative); its centred form does not.
        if (beta_mid)
            tighten(beta, *beta_mid, span);
    }
    if constexpr (k_is_point<S>) {
        if (!(beta.v >= 0.0)) {
            defined = false;
            return d;
        }
    } else {
        keep_nonnegative(beta);
        if (part(beta).is_empty()) {
            defined = false;
            return d;
        }
    }
    k = beta / nndd;
    const S root_beta = root(beta);
    return scale(d, eta * nn) - scale(n, eta * nd + (entering ? root_beta : -root_beta));
}

template <class S>
V3<S> cross_c(const V3<S>& a, const Vec3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

// Hit of the ray x + tau d with the plane o + a e1 + b e2 (Cramer's rule, §1.2):
// kappa = (d x e2) . e1, a = (d x e2) . q / kappa, b = (d x q) . e1 / kappa,
// tau = (e1 x e2) . q / kappa, q = x - o (a, b, c = 1 - a - b do not depend on |d|).
template <class S>
void plane_hit(const V3<S>& x, const V3<S>& d, const Vec3& o, const Vec3& e1, const Vec3& e2,
               S& a, S& b, S& c, S& tau, Homogeneous<S>& h, bool& defined) {
    const V3<S> q = scale(from_point(o, x), -1.0);
    const V3<S> de2 = cross_c(d, e2);
    h.kappa = dot(de2, e1);
    h.a = dot(de2, q);
    h.b = dot(cross(d, q), e1);
    h.c = h.kappa - h.a - h.b;
    h.tau = dot(q, glm::cross(e1, e2));
    if constexpr (k_is_point<S>) {
        if (!(h.kappa.v != 0.0)) {
            defined = false;
            return;
        }
    }
    a = h.a / h.kappa;
    b = h.b / h.kappa;
    c = h.c / h.kappa;
    tau = h.tau / h.kappa;
}

// The chain on `branch`; with choose_branch (points only) each T vertex's side is taken
// from the point's own sign instead. Boxes (S = Dual<Interval>) may pass `mid`, the same
// chain at the box midpoint (S = Interval), and span = {U - m_u, V - m_v}: intermediates
// are then tightened by their centred forms as they are computed.
template <class S>
Chain<S> chain(const ChainVertex& first, const ChainVertex& second, const Vec3& light,
               const geometry::Receiver& receiver, const S& u, const S& v,
               TwoVertexBranch branch, bool choose_branch, const Chain<Interval>* mid = nullptr,
               const Interval* span = nullptr) {
    Chain<S> c;
    constexpr bool boxes = std::is_same_v<S, Dual<Interval>>;
    auto tight3 = [&](V3<S>& a, const V3<Interval>& m) {
        if constexpr (boxes)
            if (mid)
                tighten(a.x, a.y, a.z, m, span);
    };
    auto tight = [&](S& a, const Interval& m) {
        if constexpr (boxes)
            if (mid)
                tighten(a, m, span);
    };
    const bounds::SpecularTriangle& t1 = first.tri;
    const bounds::SpecularTriangle& t2 = second.tri;
    c.x1 = affine(t1.p0, t1.e1, t1.e2, u, v);
    c.n1 = affine(t1.n0, t1.dn1, t1.dn2, u, v);
    c.d0 = scale(from_point(light, c.x1), -1.0);
    if constexpr (k_is_point<S>)
        c.r = root(norm2(c.d0));
    const S n1d0 = dot(c.n1, c.d0);
    if constexpr (k_is_point<S>)
        if (choose_branch)
            branch.entering1 = first.event == Event::reflection || n1d0.v < 0.0;
    const Vec3 g1 = glm::cross(t1.e1, t1.e2);
    // light1 = n1 . (pL - x1) with the branch's sign; geo1 = (g1 . (pL - x1)) (g1 . n1).
    c.light1 = branch.entering1 || first.event == Event::reflection ? -n1d0 : n1d0;
    c.geo1 = first.event == Event::reflection ? -dot(c.d0, g1) * dot(c.n1, g1) : lift<S>(1.0);
    c.d1 = scatter(c.d0, c.n1, first.event, branch.entering1, first.ior, c.eta1, c.k1, c.beta1,
                   c.defined, mid ? &mid->beta1 : nullptr, span);
    if (!c.defined)
        return c;
    tight3(c.d1, mid ? mid->d1 : V3<Interval>{});
    plane_hit(c.x1, c.d1, t2.p0, t2.e1, t2.e2, c.u2, c.v2, c.w2, c.tau1, c.hit2, c.defined);
    if (!c.defined)
        return c;
    if (mid) {
        tight(c.u2, mid->u2);
        tight(c.v2, mid->v2);
        tight(c.w2, mid->w2);
        tight(c.tau1, mid->tau1);
    }
    c.x2 = affine(t2.p0, t2.e1, t2.e2, c.u2, c.v2);
    c.n2 = affine(t2.n0, t2.dn1, t2.dn2, c.u2, c.v2);
    tight3(c.x2, mid ? mid->x2 : V3<Interval>{});
    tight3(c.n2, mid ? mid->n2 : V3<Interval>{});
    const S n2d1 = dot(c.n2, c.d1);
    if constexpr (k_is_point<S>)
        if (choose_branch)
            branch.entering2 = second.event == Event::reflection || n2d1.v < 0.0;
    const Vec3 g2 = glm::cross(t2.e1, t2.e2);
    c.in2 = branch.entering2 || second.event == Event::reflection ? -n2d1 : n2d1;
    c.geo2 = second.event == Event::reflection ? -dot(c.d1, g2) * dot(c.n2, g2) : lift<S>(1.0);
    c.d2 = scatter(c.d1, c.n2, second.event, branch.entering2, second.ior, c.eta2, c.k2,
                   c.beta2, c.defined, mid ? &mid->beta2 : nullptr, span);
    if (!c.defined)
        return c;
    tight3(c.d2, mid ? mid->d2 : V3<Interval>{});
    S w3{};
    plane_hit(c.x2, c.d2, receiver.origin, receiver.edge_u, receiver.edge_v, c.u3, c.v3, w3,
              c.tau2, c.hit3, c.defined);
    if (mid) {
        tight(c.u3, mid->u3);
        tight(c.v3, mid->v3);
        tight(c.tau2, mid->tau2);
    }
    c.facing = -dot(c.d2, receiver.scaled_normal());
    c.branch = branch;
    return c;
}

// True when the branch's side rules hold strictly at a point (TwoVertexPoint::sides_ok);
// leaving T sides allow n . d_in = 0 (the sign rule of evaluate_two_vertex).
inline bool positive_sign(double x, Event event, bool entering) {
    return event == Event::refraction && !entering ? x >= 0.0 : x > 0.0;
}

}  // namespace caustics::solve::detail
