// SPDX-License-Identifier: Apache-2.0
// Scalar-generic pieces of the specular path solver: first-order dual numbers over
// double or Interval, 3-vectors of any scalar, the half-vector residual and the
// forward map (same ray geometry as tests/support/forward_oracle.cpp).
#pragma once

#include <cmath>
#include <limits>
#include <optional>

#include "common/bounds/chain_polynomials.h"
#include "common/geometry/vec.h"
#include "common/math/interval.h"
#include "common/solve/specular_solve.h"

namespace caustics::solve::detail {

using math::Interval;

// Forward-mode dual number in two variables (u, v): value and both partials. Over
// T = Interval each part encloses the true value on a box (natural extension).
template <class T>
struct Dual {
    T v{}, du{}, dv{};
};

template <class T>
Dual<T> operator+(const Dual<T>& a, const Dual<T>& b) {
    return {a.v + b.v, a.du + b.du, a.dv + b.dv};
}
template <class T>
Dual<T> operator-(const Dual<T>& a, const Dual<T>& b) {
    return {a.v - b.v, a.du - b.du, a.dv - b.dv};
}
template <class T>
Dual<T> operator-(const Dual<T>& a) {
    return {-a.v, -a.du, -a.dv};
}
// Product rule (ab)' = a'b + ab'.
template <class T>
Dual<T> operator*(const Dual<T>& a, const Dual<T>& b) {
    return {a.v * b.v, a.du * b.v + a.v * b.du, a.dv * b.v + a.v * b.dv};
}
// Quotient rule (a/b)' = (a' - (a/b) b') / b.
template <class T>
Dual<T> operator/(const Dual<T>& a, const Dual<T>& b) {
    const T q = a.v / b.v;
    return {q, (a.du - q * b.du) / b.v, (a.dv - q * b.dv) / b.v};
}
template <class T>
Dual<T> operator+(const Dual<T>& a, double b) {
    return {a.v + b, a.du, a.dv};
}
template <class T>
Dual<T> operator+(double a, const Dual<T>& b) {
    return {a + b.v, b.du, b.dv};
}
template <class T>
Dual<T> operator-(double a, const Dual<T>& b) {
    return {a - b.v, -b.du, -b.dv};
}
template <class T>
Dual<T> operator*(const Dual<T>& a, double b) {
    return {a.v * b, a.du * b, a.dv * b};
}
template <class T>
Dual<T> operator*(double a, const Dual<T>& b) {
    return {a * b.v, a * b.du, a * b.dv};
}

// x^2 (non-negative enclosure for intervals straddling 0) and sqrt, per scalar type.
inline double square(double a) { return a * a; }
inline Interval square(const Interval& a) {
    return math::intersect(a * a, Interval(0.0, std::numeric_limits<double>::infinity()));
}
template <class T>
Dual<T> square(const Dual<T>& a) {
    const T two_a = 2.0 * a.v;
    return {square(a.v), two_a * a.du, two_a * a.dv};
}
inline double root(double a) { return std::sqrt(a); }
inline Interval root(const Interval& a) { return math::sqrt(a); }
// (sqrt a)' = a' / (2 sqrt a).
template <class T>
Dual<T> root(const Dual<T>& a) {
    const T s = root(a.v);
    const T two_s = 2.0 * s;
    return {s, a.du / two_s, a.dv / two_s};
}

inline double value(double a) { return a; }
inline double value(const Dual<double>& a) { return a.v; }

template <class S>
struct V3 {
    S x{}, y{}, z{};
};
template <class S>
V3<S> operator+(const V3<S>& a, const V3<S>& b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class S>
V3<S> operator-(const V3<S>& a, const V3<S>& b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class S, class K>
V3<S> scale(const V3<S>& a, const K& k) {
    return {a.x * k, a.y * k, a.z * k};
}
template <class S>
S dot(const V3<S>& a, const V3<S>& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class S>
S dot(const V3<S>& a, const Vec3& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class S>
V3<S> cross(const V3<S>& a, const V3<S>& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
// Returns c - p for a constant point c.
template <class S>
V3<S> from_point(const Vec3& c, const V3<S>& p) {
    return {c.x - p.x, c.y - p.y, c.z - p.z};
}
// a / |a|.
template <class S>
V3<S> unit(const V3<S>& a) {
    const S len = root(square(a.x) + square(a.y) + square(a.z));
    return {a.x / len, a.y / len, a.z / len};
}
// Returns o + u a + v b (affine in the barycentrics).
template <class S>
V3<S> affine(const Vec3& o, const Vec3& a, const Vec3& b, const S& u, const S& v) {
    return {o.x + (u * a.x + v * b.x), o.y + (u * a.y + v * b.y),
            o.z + (u * a.z + v * b.z)};
}

// One half-vector problem: triangle, end points, weights of h = ci w_i + co w_o and two
// fixed orthonormal tangents t1, t2 of the triangle plane.
struct Problem {
    bounds::SpecularTriangle tri;
    Vec3 light{0.0}, x2{0.0}, g{0.0}, t1{0.0}, t2{0.0};
    double ci = 1.0, co = 1.0;
};

// Signs every admissible point of a sub-problem has (+1 / -1 strict, 0 = no rule).
struct SideRule {
    int light_side = 0, out_side = 0, g_side = 0;
};

// Residual and side functions at (u, v). r0, r1 = (h x n) . t_k vanish iff h || n where
// n . g != 0 (generalized half-vector condition: R h = w_i + w_o, Walter et al. 2007
// eq. 13; T h = eta w_i + w_o with eta = eta_i / eta_o, ibid. eq. 16, both up to scale).
// light_side = n . (pL - x1), out_side = n . (x2 - x1), g_side = g . n.
template <class S>
struct Eval {
    S r0{}, r1{}, light_side{}, out_side{}, g_side{};
};

template <class S>
Eval<S> evaluate(const Problem& p, const S& u, const S& v) {
    const bounds::SpecularTriangle& t = p.tri;
    const V3<S> x1 = affine(t.p0, t.e1, t.e2, u, v);
    const V3<S> n = affine(t.n0, t.dn1, t.dn2, u, v);
    const V3<S> a = from_point(p.light, x1);
    const V3<S> b = from_point(p.x2, x1);
    const V3<S> h = scale(unit(a), p.ci) + scale(unit(b), p.co);
    const V3<S> r = cross(h, n);
    return {dot(r, p.t1), dot(r, p.t2), dot(n, a), dot(n, b), dot(n, p.g)};
}

// The traced ray through (u, v) and its hit on the plane {X : n_r . (X - x2) = 0}.
template <class S>
struct Forward {
    V3<S> x1, incident, outgoing, normal, hit;  // normal: unit n(u, v)
    S r{};                                      // |x1 - pL|
    double eta = 1.0;
    bool entering = true;  // n . (x1 - pL) < 0
    bool defined = false;  // false: zero normal, light at x1, TIR or no plane hit
};

// Reflection d1 = d - 2 (n^ . d) n^. Refraction (unit-vector Snell, pbrt-v4 §9.3):
// t = eta d + (eta c - sqrt(k)) m, m = normal on the incident side, c = -m . d,
// k = 1 - eta^2 (1 - c^2); k < 0 is total internal reflection. Plane hit
// X = x1 + tau d1, tau = n_r . (x2 - x1) / (n_r . d1).
template <class S>
Forward<S> trace(const bounds::SpecularTriangle& t, const Vec3& light, const S& u,
                 const S& v, Event event, double ior, const Vec3& x2,
                 const Vec3& plane_normal) {
    Forward<S> f;
    f.x1 = affine(t.p0, t.e1, t.e2, u, v);
    const V3<S> n = affine(t.n0, t.dn1, t.dn2, u, v);
    const V3<S> d0 = scale(from_point(light, f.x1), -1.0);
    const S n_len = root(dot(n, n));
    f.r = root(dot(d0, d0));
    if (!(value(n_len) > 0.0) || !(value(f.r) > 0.0))
        return f;
    f.normal = {n.x / n_len, n.y / n_len, n.z / n_len};
    f.incident = {d0.x / f.r, d0.y / f.r, d0.z / f.r};
    const S c_n = dot(f.normal, f.incident);
    f.entering = value(c_n) < 0.0;
    if (event == Event::reflection) {
        f.outgoing = f.incident - scale(f.normal, 2.0 * c_n);
    } else {
        const V3<S> m = f.entering ? f.normal : scale(f.normal, -1.0);
        const S c = f.entering ? -c_n : c_n;
        f.eta = f.entering ? 1.0 / ior : ior;
        const S k = 1.0 - f.eta * f.eta * (1.0 - c * c);
        if (!(value(k) >= 0.0))
            return f;
        f.outgoing = scale(f.incident, f.eta) + scale(m, f.eta * c - root(k));
    }
    const S denom = dot(f.outgoing, plane_normal);
    if (!(value(denom) != 0.0))
        return f;
    const V3<S> to_x2 = from_point(x2, f.x1);
    const S tau = dot(to_x2, plane_normal) / denom;
    f.hit = f.x1 + scale(f.outgoing, tau);
    f.defined = true;
    return f;
}

// Forward-trace validation of a root (u, v) with the oracle's admissibility rules
// (specular_solve.h); on success the path with its irradiance (path_geometry.cpp).
std::optional<SpecularPath> validate_path(const bounds::SpecularTriangle& tri,
                                          const Vec3& light, const Vec3& x2, Event event,
                                          double ior, double u, double v,
                                          const SolveOptions& options);

}  // namespace caustics::solve::detail
