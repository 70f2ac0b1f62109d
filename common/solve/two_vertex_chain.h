// SPDX-License-Identifier: Apache-2.0
// The two-vertex chain, generic over the scalar: Dual<double> (points with derivatives),
// Dual<Interval> (boxes with derivative enclosures) and Interval (boxes, values only).
// Internal to two_vertex_map.cpp and two_vertex_solve.cpp.
#pragma once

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
// TwoVertexBoxImage; n1, n2 unnormalized as interpolated).
template <class S>
struct Chain {
    bool defined = true;  // points: every step defined; boxes: false = surely undefined
    TwoVertexBranch branch;
    double eta1 = 1.0, eta2 = 1.0;
    V3<S> x1, n1, w0, d1, x2, n2, d2;
    S r{}, light1{}, geo1{}, k1{}, u2{}, v2{}, w2{}, tau1{}, in2{}, geo2{}, k2{}, u3{}, v3{},
        tau2{}, facing{};
};

// Scattering of unit incident w at unit normal nh: R reflects, T refracts on the given
// side (Snell in unit form as solve_math.h trace: t = eta w + (eta c - sqrt(k)) m, m the
// normal on the incident side, c = -m . w, k = 1 - eta^2 (1 - c^2), k < 0 TIR).
template <class S>
V3<S> scatter(const V3<S>& w, const V3<S>& nh, Event event, bool entering, double ior,
              double& eta, S& k, bool& defined) {
    const S cn = dot(nh, w);
    if (event == Event::reflection) {
        eta = 1.0;
        k = lift<S>(1.0);
        return w - scale(nh, 2.0 * cn);
    }
    const V3<S> m = entering ? nh : scale(nh, -1.0);
    const S c = entering ? -cn : cn;
    eta = entering ? 1.0 / ior : ior;
    k = 1.0 - eta * eta * (1.0 - square(c));
    if constexpr (k_is_point<S>) {
        if (!(k.v >= 0.0)) {
            defined = false;
            return w;
        }
    } else {
        keep_nonnegative(k);
        if (part(k).is_empty()) {
            defined = false;
            return w;
        }
    }
    return scale(w, eta) + scale(m, eta * c - root(k));
}

template <class S>
V3<S> cross_c(const V3<S>& a, const Vec3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

// Hit of the ray x + tau d with the plane o + a e1 + b e2 (Cramer's rule, §1.2):
// kappa = (d x e2) . e1, a = (d x e2) . q / kappa, b = (d x q) . e1 / kappa,
// tau = (e1 x e2) . q / kappa, q = x - o.
template <class S>
void plane_hit(const V3<S>& x, const V3<S>& d, const Vec3& o, const Vec3& e1, const Vec3& e2,
               S& a, S& b, S& c, S& tau, bool& defined) {
    const V3<S> q = scale(from_point(o, x), -1.0);
    const V3<S> de2 = cross_c(d, e2);
    const S kappa = dot(de2, e1);
    if constexpr (k_is_point<S>) {
        if (!(kappa.v != 0.0)) {
            defined = false;
            return;
        }
    }
    const S ah = dot(de2, q);
    const S bh = dot(cross(d, q), e1);
    a = ah / kappa;
    b = bh / kappa;
    c = (kappa - ah - bh) / kappa;
    tau = dot(q, glm::cross(e1, e2)) / kappa;
}

// The chain on `branch`; with choose_branch (points only) each T vertex's side is taken
// from the point's own sign instead.
template <class S>
Chain<S> chain(const ChainVertex& first, const ChainVertex& second, const Vec3& light,
               const geometry::Receiver& receiver, const S& u, const S& v,
               TwoVertexBranch branch, bool choose_branch) {
    Chain<S> c;
    const bounds::SpecularTriangle& t1 = first.tri;
    const bounds::SpecularTriangle& t2 = second.tri;
    c.x1 = affine(t1.p0, t1.e1, t1.e2, u, v);
    c.n1 = affine(t1.n0, t1.dn1, t1.dn2, u, v);
    const V3<S> d0 = scale(from_point(light, c.x1), -1.0);
    c.r = root(dot(d0, d0));
    const S n1_len = root(dot(c.n1, c.n1));
    if constexpr (k_is_point<S>) {
        if (!(c.r.v > 0.0) || !(n1_len.v > 0.0)) {
            c.defined = false;
            return c;
        }
    }
    c.w0 = {d0.x / c.r, d0.y / c.r, d0.z / c.r};
    const V3<S> n1h{c.n1.x / n1_len, c.n1.y / n1_len, c.n1.z / n1_len};
    const S n1d0 = dot(c.n1, d0);
    if constexpr (k_is_point<S>)
        if (choose_branch)
            branch.entering1 = first.event == Event::reflection || n1d0.v < 0.0;
    const Vec3 g1 = glm::cross(t1.e1, t1.e2);
    // light1 = n1 . (pL - x1) with the branch's sign; geo1 = (g1 . (pL - x1)) (g1 . n1).
    c.light1 = branch.entering1 || first.event == Event::reflection ? -n1d0 : n1d0;
    c.geo1 = first.event == Event::reflection ? -dot(d0, g1) * dot(c.n1, g1) : lift<S>(1.0);
    c.d1 =
        scatter(c.w0, n1h, first.event, branch.entering1, first.ior, c.eta1, c.k1, c.defined);
    if (!c.defined)
        return c;
    plane_hit(c.x1, c.d1, t2.p0, t2.e1, t2.e2, c.u2, c.v2, c.w2, c.tau1, c.defined);
    if (!c.defined)
        return c;
    c.x2 = affine(t2.p0, t2.e1, t2.e2, c.u2, c.v2);
    c.n2 = affine(t2.n0, t2.dn1, t2.dn2, c.u2, c.v2);
    const S n2_len = root(dot(c.n2, c.n2));
    if constexpr (k_is_point<S>) {
        if (!(n2_len.v > 0.0)) {
            c.defined = false;
            return c;
        }
    }
    const V3<S> n2h{c.n2.x / n2_len, c.n2.y / n2_len, c.n2.z / n2_len};
    const S n2d1 = dot(c.n2, c.d1);
    if constexpr (k_is_point<S>)
        if (choose_branch)
            branch.entering2 = second.event == Event::reflection || n2d1.v < 0.0;
    const Vec3 g2 = glm::cross(t2.e1, t2.e2);
    c.in2 = branch.entering2 || second.event == Event::reflection ? -n2d1 : n2d1;
    c.geo2 = second.event == Event::reflection ? -dot(c.d1, g2) * dot(c.n2, g2) : lift<S>(1.0);
    c.d2 =
        scatter(c.d1, n2h, second.event, branch.entering2, second.ior, c.eta2, c.k2, c.defined);
    if (!c.defined)
        return c;
    S w3{};
    plane_hit(c.x2, c.d2, receiver.origin, receiver.edge_u, receiver.edge_v, c.u3, c.v3, w3,
              c.tau2, c.defined);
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
