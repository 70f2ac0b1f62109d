// SPDX-License-Identifier: Apache-2.0
#include "common/bounds/chain_polynomials.h"

#include <array>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

#include "common/math/bernstein.h"
#include "common/math/poly2.h"
#include "common/math/remainder.h"

namespace caustics::bounds {

SpecularTriangle specular_triangle_of(const geometry::Mesh& mesh, std::size_t t) {
    const geometry::Triangle tri = mesh.triangle(t);
    const Vec3 n0 = mesh.normal(t, 0);
    return SpecularTriangle{tri.p0, tri.e1, tri.e2, n0, mesh.normal(t, 1) - n0,
                            mesh.normal(t, 2) - n0};
}

namespace {

using math::Polynomial;

constexpr double k_eps = std::numeric_limits<double>::epsilon();

// A vector of three polynomials (one per coordinate), for either polynomial type: the
// generic Polynomial (T, 4 variables) or the fixed-size two-variable kernel P2 (R). The
// helpers below run the same operations in the same order for both.
template <typename P>
struct PolyVec3 {
    P x, y, z;
};

template <typename P>
P dot(const PolyVec3<P>& a, const PolyVec3<P>& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <typename P>
P dot(const PolyVec3<P>& a, const Vec3& c) { return a.x * c.x + a.y * c.y + a.z * c.z; }
template <typename P>
PolyVec3<P> scale(const PolyVec3<P>& a, const P& f) { return {a.x * f, a.y * f, a.z * f}; }
template <typename P>
PolyVec3<P> sub(const PolyVec3<P>& a, const PolyVec3<P>& b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <typename P>
PolyVec3<P> sub(const PolyVec3<P>& a, const Vec3& c) { return {a.x - c.x, a.y - c.y, a.z - c.z}; }

// ||p||_1 plus p's error bound, and adding to the error bound, per polynomial type.
double l1_with_error(const Polynomial& p) {
    double norm = p.error_bound();
    for (double coefficient : p.coefficients())
        norm += std::fabs(coefficient);
    return norm;
}
double l1_with_error(const math::detail::P2& p) {
    double norm = p.err;
    for (int i = 0, n = p.size(); i < n; ++i)
        norm += std::fabs(p.c[i]);
    return norm;
}
void add_error(Polynomial& p, double e) { p.add_error_bound(e); }
void add_error(math::detail::P2& p, double e) { math::detail::p2_add_error(p, e); }

// a . (c x e) for a polynomial vector a and constant vectors c, e. The rounding of the
// constant c x e (<= 2 eps (|c_j e_k| + |c_k e_j|) per component) is added to the
// result's error bound as sum_k ||a_k||_1 err_k.
template <typename P>
P mixed(const PolyVec3<P>& a, const Vec3& c, const Vec3& e) {
    const Vec3 ce = glm::cross(c, e);
    P r = dot(a, ce);
    const Vec3 ac = glm::abs(c), ae = glm::abs(e);
    const Vec3 err = 2.0 * k_eps * Vec3(ac.y * ae.z + ac.z * ae.y, ac.z * ae.x + ac.x * ae.z,
                                        ac.x * ae.y + ac.y * ae.x);
    const P* comps[3] = {&a.x, &a.y, &a.z};
    double propagated = 0.0;
    for (int k = 0; k < 3; ++k)
        propagated += l1_with_error(*comps[k]) * err[k];
    add_error(r, propagated * (1.0 + 8.0 * k_eps));
    return r;
}

// The affine polynomial c0 + s cs + t ct (per coordinate) in num_vars variables, with
// the rounding of the box constants (c0 = base + u0 e1 + v0 e2, cs = du e1, ct = dv e2)
// added to each coordinate's error bound.
PolyVec3<Polynomial> affine(int num_vars, int s_var, int t_var, const Vec3& base, const Vec3& e1,
                const Vec3& e2, const Box& box) {
    const Vec3 c0 = base + box.u0 * e1 + box.v0 * e2;
    const Vec3 cs = box.du * e1, ct = box.dv * e2;
    const Vec3 err = 3.0 * k_eps *
                     (glm::abs(base) + glm::abs(box.u0 * e1) + glm::abs(box.v0 * e2) +
                      glm::abs(cs) + glm::abs(ct));
    math::Degrees deg{};
    deg[s_var] = 1;
    deg[t_var] = 1;
    PolyVec3<Polynomial> out;
    Polynomial* comps[3] = {&out.x, &out.y, &out.z};
    for (int k = 0; k < 3; ++k) {
        Polynomial p(num_vars, deg);
        std::array<int, math::k_max_vars> e{};
        p.set_coefficient(std::span<const int>(e.data(), num_vars), c0[k]);
        e[s_var] = 1;
        p.set_coefficient(std::span<const int>(e.data(), num_vars), cs[k]);
        e[s_var] = 0;
        e[t_var] = 1;
        p.set_coefficient(std::span<const int>(e.data(), num_vars), ct[k]);
        p.add_error_bound(err[k]);
        *comps[k] = std::move(p);
    }
    return out;
}

// Fills the receiver-coordinate polynomials for a direction field d1 from points x1
// (Cramer's rule for x1 + tau d1 = o + u2 eu + v2 ev, §2):
//   k2 = (d1 x ev) . eu,  u2p = (d1 x ev) . (x1 - o),  v2p = ((x1 - o) x eu) . d1.
template <typename P>
struct ReceiverMap {
    P u_num, v_num, denom, tau_num;
};

template <typename P>
ReceiverMap<P> receiver_map(const PolyVec3<P>& x1, const PolyVec3<P>& d1,
                            const geometry::Receiver& rc) {
    const PolyVec3<P> o = sub(x1, rc.origin);
    // (d1 x ev) . w = d1 . (ev x w); with w = eu (constant) and w = o (polynomial).
    ReceiverMap<P> m;
    m.denom = mixed(d1, rc.edge_v, rc.edge_u);
    // (d1 x ev) . o = o . (d1 x ev): expand the cross product with the constant ev.
    const Vec3& ev = rc.edge_v;
    const PolyVec3<P> d1_x_ev{d1.y * ev.z - d1.z * ev.y, d1.z * ev.x - d1.x * ev.z,
                              d1.x * ev.y - d1.y * ev.x};
    m.u_num = dot(o, d1_x_ev);
    const Vec3& eu = rc.edge_u;
    const PolyVec3<P> o_x_eu{o.y * eu.z - o.z * eu.y, o.z * eu.x - o.x * eu.z,
                             o.x * eu.y - o.y * eu.x};
    m.v_num = dot(o_x_eu, d1);
    // tau = (o . (eu x ev)) / k2.
    m.tau_num = mixed(o, rc.edge_u, rc.edge_v);
    return m;
}

// ---- The reflection chain on the stack (math::detail::P2): the same operations, in
// the same order, with the same error bounds as the generic helpers above. ----
using math::detail::P2;

using V3 = PolyVec3<P2>;

V3 affine2(const Vec3& base, const Vec3& e1, const Vec3& e2, const Box& box) {
    const Vec3 c0 = base + box.u0 * e1 + box.v0 * e2;
    const Vec3 cs = box.du * e1, ct = box.dv * e2;
    const Vec3 err = 3.0 * k_eps *
                     (glm::abs(base) + glm::abs(box.u0 * e1) + glm::abs(box.v0 * e2) +
                      glm::abs(cs) + glm::abs(ct));
    V3 out;
    P2* comps[3] = {&out.x, &out.y, &out.z};
    for (int k = 0; k < 3; ++k) {
        P2& p = *comps[k];
        math::detail::p2_zero(p, 1, 1);
        p.c[0] = c0[k];  // exponent (0, 0)
        p.c[2] = cs[k];  // (1, 0)
        p.c[1] = ct[k];  // (0, 1)
        math::detail::p2_add_error(p, err[k]);
    }
    return out;
}

}  // namespace

BoxPolynomials reflection_polynomials(const SpecularTriangle& tri, const Box& box,
                                      const Vec3& light, const geometry::Receiver& receiver) {
    using math::detail::p2_to;
    BoxPolynomials out;
    out.num_vars = 2;
    out.s_var = 0;
    out.t_var = 1;
    const V3 x1 = affine2(tri.p0, tri.e1, tri.e2, box);
    const V3 n1 = affine2(tri.n0, tri.dn1, tri.dn2, box);
    const V3 d0 = sub(x1, light);
    // d1 = d0 (n1 . n1) - 2 n1 (n1 . d0): the mirror direction scaled by |n1|^2 (§2).
    const P2 nn = dot(n1, n1);
    const P2 nd = dot(n1, d0);
    const V3 d1 = sub(scale(d0, nn), scale(n1, nd * 2.0));
    const ReceiverMap<P2> map = receiver_map(x1, d1, receiver);
    // s0 = -(n1 . d0): light on the shading-normal side. s1 = tau_num * k2 ~ sign(tau).
    // s2 = -(g . d0)(g . n1): light on the geometric side the shading normal points to.
    const Vec3 g = glm::cross(tri.e1, tri.e2);
    out.validity[0] = p2_to(-nd);
    out.validity[1] = p2_to(map.tau_num * map.denom);
    out.validity[2] = p2_to(-(dot(d0, g) * dot(n1, g)));
    out.validity_count = 3;
    out.light_distance2 = p2_to(dot(d0, d0));
    out.u_num = p2_to(map.u_num);
    out.v_num = p2_to(map.v_num);
    out.denom = p2_to(map.denom);
    out.irr_u_num = out.u_num;
    out.irr_v_num = out.v_num;
    out.irr_denom = out.denom;
    return out;
}

BoxPolynomials refraction_polynomials(const SpecularTriangle& tri, const Box& box,
                                      const Vec3& light, const geometry::Receiver& receiver,
                                      double ior, RefractionSide side) {
    constexpr int k_x = 0, k_y = 1, k_s = 2, k_t = 3;
    BoxPolynomials out;
    out.num_vars = 4;
    out.s_var = k_s;
    out.t_var = k_t;
    const double sign = side == RefractionSide::entering ? 1.0 : -1.0;
    const double eta = side == RefractionSide::entering ? 1.0 / ior : ior;
    const PolyVec3<Polynomial> x1 = affine(4, k_s, k_t, tri.p0, tri.e1, tri.e2, box);
    // n' = the shading normal turned toward the light's side.
    const PolyVec3<Polynomial> n1 = affine(4, k_s, k_t, sign * tri.n0, sign * tri.dn1, sign * tri.dn2, box);
    const PolyVec3<Polynomial> d0 = sub(x1, light);
    const Polynomial nn = dot(n1, n1);
    const Polynomial nd = dot(n1, d0);
    const Polynomial dd = dot(d0, d0);
    // beta = (n.n)(d0.d0) - eta^2 [(n.n)(d0.d0) - (n.d0)^2] (§3); beta < 0: total
    // internal reflection.
    const Polynomial nn_dd = nn * dd;
    const Polynomial beta = nn_dd - (nn_dd - nd * nd) * (eta * eta);
    // The part of d1 without the square root: eta [(n.n) d0 - (n.d0) n].
    const PolyVec3<Polynomial> tangential = sub(scale(d0, nn * eta), scale(n1, nd * eta));
    const math::Interval beta_range = math::to_bernstein(beta).coefficient_range();
    out.light_distance2 = dd;
    out.validity[0] = -nd;
    out.validity_count = 3;
    if (!(beta_range.upper() > 0.0)) {  // total internal reflection on the whole box
        out.inadmissible = true;
        return out;
    }
    if (!std::isfinite(beta_range.upper()) || !std::isfinite(beta_range.lower())) {
        // Overflow: nothing can be bounded. A zero denominator leaves the position
        // unresolved (whole receiver) and the irradiance unbounded; validity unknown.
        out.irradiance_available = false;
        out.u_num = out.v_num = out.denom = Polynomial(4);
        out.validity[1] = out.validity[2] = Polynomial::constant(4, 1.0);
        return out;
    }
    // Position: d1 = tangential - sqrt(beta) n with sqrt(beta) in envelope A (y).
    const math::SqrtLineEnvelope env_a = math::make_sqrt_line_envelope(beta_range);
    const Polynomial root_a = math::sqrt_line_polynomial(beta, env_a, k_y);
    ReceiverMap<Polynomial> map = receiver_map(x1, sub(tangential, scale(n1, root_a)), receiver);
    out.validity[1] = map.tau_num * map.denom;
    out.validity[2] = beta;  // > 0 where the refracted ray exists
    out.u_num = std::move(map.u_num);
    out.v_num = std::move(map.v_num);
    out.denom = std::move(map.denom);
    // Irradiance: envelope B (x, y) reproduces value and (s, t)-derivatives exactly.
    const auto env_b = math::make_sqrt_mean_value_envelope(beta_range);
    if (!env_b) {
        out.irradiance_available = false;
        return out;
    }
    const Polynomial root_b = math::sqrt_mean_value_polynomial(beta, *env_b, k_x, k_y);
    ReceiverMap<Polynomial> irr = receiver_map(x1, sub(tangential, scale(n1, root_b)), receiver);
    out.irr_u_num = std::move(irr.u_num);
    out.irr_v_num = std::move(irr.v_num);
    out.irr_denom = std::move(irr.denom);
    return out;
}

}  // namespace caustics::bounds
