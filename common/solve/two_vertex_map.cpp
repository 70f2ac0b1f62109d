// SPDX-License-Identifier: Apache-2.0
// The two-vertex forward map (two_vertex_map.h): point evaluation with derivatives and
// irradiance, interval images of (u1, v1) boxes.
#include "common/solve/two_vertex_map.h"

#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

#include "common/geometry/triangle.h"
#include "common/solve/two_vertex_chain.h"

namespace caustics::solve {
namespace {

using detail::Chain;
using detail::Dual;
using detail::Interval;

// Degenerate triangles (geometry::Triangle::is_degenerate) or receiver: no map.
bool degenerate(const ChainVertex& first, const ChainVertex& second,
                const geometry::Receiver& receiver) {
    const geometry::Triangle a{first.tri.p0, first.tri.e1, first.tri.e2};
    const geometry::Triangle b{second.tri.p0, second.tri.e1, second.tri.e2};
    return a.is_degenerate() || b.is_degenerate() || receiver.is_degenerate();
}

Vec3 vec_of(const detail::V3<Dual<double>>& a) { return Vec3(a.x.v, a.y.v, a.z.v); }

Vec3 unit_or_zero(const Vec3& a) {
    const double len = glm::length(a);
    return len > 0.0 ? a / len : Vec3(0.0);
}

TwoVertexPoint point_of(const ChainVertex& first, const ChainVertex& second, const Vec3& light,
                        const geometry::Receiver& receiver, double u1, double v1,
                        TwoVertexBranch branch, bool choose, bool two_sided) {
    using D = Dual<double>;
    if (degenerate(first, second, receiver)) {
        TwoVertexPoint p;
        p.u1 = u1;
        p.v1 = v1;
        return p;
    }
    const Chain<D> c = detail::chain(first, second, light, receiver, D{u1, 1.0, 0.0},
                                     D{v1, 0.0, 1.0}, branch, choose);
    TwoVertexPoint p;
    p.u1 = u1;
    p.v1 = v1;
    p.x1 = vec_of(c.x1);
    p.r = c.r.v;
    p.d0 = unit_or_zero(vec_of(c.d0));
    p.n1 = unit_or_zero(vec_of(c.n1));
    if (!c.defined)
        return p;
    p.entering1 = c.branch.entering1;
    p.entering2 = c.branch.entering2;
    p.eta1 = c.eta1;
    p.eta2 = c.eta2;
    p.d1 = unit_or_zero(vec_of(c.d1));
    p.u2 = c.u2.v;
    p.v2 = c.v2.v;
    p.tau1 = c.tau1.v * glm::length(vec_of(c.d1));  // d1 is not unit: a distance
    p.x2 = vec_of(c.x2);
    p.n2 = unit_or_zero(vec_of(c.n2));
    p.d2 = unit_or_zero(vec_of(c.d2));
    p.u3 = c.u3.v;
    p.v3 = c.v3.v;
    p.tau2 = c.tau2.v * glm::length(vec_of(c.d2));
    p.x3 = p.x2 + c.tau2.v * vec_of(c.d2);
    p.du3[0] = c.u3.du;
    p.du3[1] = c.u3.dv;
    p.dv3[0] = c.v3.du;
    p.dv3[1] = c.v3.dv;
    p.det = p.du3[0] * p.dv3[1] - p.du3[1] * p.dv3[0];
    const double values[] = {p.u2, p.v2, p.u3, p.v3, p.tau1, p.tau2, p.det};
    for (double x : values)
        if (!std::isfinite(x))
            return p;
    p.defined = true;
    const bool r1 = first.event == Event::reflection, r2 = second.event == Event::reflection;
    p.sides_ok = detail::positive_sign(c.light1.v, first.event, c.branch.entering1) &&
                 (!r1 || c.geo1.v > 0.0) && c.tau1.v > 0.0 &&
                 detail::positive_sign(c.in2.v, second.event, c.branch.entering2) &&
                 (!r2 || c.geo2.v > 0.0) && c.tau2.v > 0.0 && (two_sided || c.facing.v > 0.0);
    const bool inside1 = u1 >= 0.0 && v1 >= 0.0 && u1 + v1 <= 1.0;
    const bool inside2 = p.u2 >= 0.0 && p.v2 >= 0.0 && c.w2.v >= 0.0;
    p.admissible = p.sides_ok && inside1 && inside2;
    p.on_receiver = p.u3 >= 0.0 && p.u3 <= 1.0 && p.v3 >= 0.0 && p.v3 <= 1.0;
    // E = h x_u / (r^3 |det J|), h = |g1 . (pL - x1)| / |g1|, x_u = |g1| / |nR| (§2.1).
    const Vec3 g1 = glm::cross(first.tri.e1, first.tri.e2);
    const double g1_len = glm::length(g1);
    const double area_r = receiver.area();
    const double h = std::fabs(glm::dot(g1, p.d0)) * p.r / g1_len;
    const double jac = std::fabs(p.det) * area_r;
    if (!(g1_len > 0.0) || !(area_r > 0.0))
        p.irradiance = 0.0;
    else if (!(jac > 0.0))
        p.irradiance = std::numeric_limits<double>::infinity();
    else
        p.irradiance = h * g1_len / (p.r * p.r * p.r * jac);
    return p;
}

Interval entire() { return Interval::entire(); }

// The exclusion tests of TwoVertexBoxImage::empty.
bool surely_inadmissible(const TwoVertexBoxImage& m, const ChainVertex& first,
                         const ChainVertex& second, TwoVertexBranch b, bool two_sided,
                         const bounds::Box& box) {
    auto below = [](const Interval& x, Event e, bool entering) {
        // no point with x > 0 (or x >= 0 for a leaving T vertex)
        return e == Event::refraction && !entering ? x.upper() < 0.0 : !(x.upper() > 0.0);
    };
    const Interval s1 = Interval(box.u0) + Interval(box.v0);
    const Interval all[] = {m.u2,   m.v2,  m.w2,   m.u3,   m.v3,     m.light1, m.geo1,
                            m.tau1, m.in2, m.geo2, m.tau2, m.facing, m.k1,     m.k2};
    for (const Interval& x : all)
        if (x.is_empty())
            return true;  // no real value anywhere on the box: the map is undefined there
    // T2-insideness and tau1 > 0 in homogeneous form: u2_hat, v2_hat, w2_hat >= 0 and
    // tau1_hat > 0 for kappa2 > 0, all reversed for kappa2 < 0 (also where kappa2 straddles
    // 0 and the ratios are unbounded); tau2_hat kappa3 > 0 likewise.
    const bool plus2 = m.kappa2.upper() > 0.0 && m.u2_hat.upper() >= 0.0 &&
                       m.v2_hat.upper() >= 0.0 && m.w2_hat.upper() >= 0.0 &&
                       m.tau1_hat.upper() > 0.0;
    const bool minus2 = m.kappa2.lower() < 0.0 && m.u2_hat.lower() <= 0.0 &&
                        m.v2_hat.lower() <= 0.0 && m.w2_hat.lower() <= 0.0 &&
                        m.tau1_hat.lower() < 0.0;
    const bool plus3 = m.kappa3.upper() > 0.0 && m.tau2_hat.upper() > 0.0;
    const bool minus3 = m.kappa3.lower() < 0.0 && m.tau2_hat.lower() < 0.0;
    if (!(plus2 || minus2) || !(plus3 || minus3))
        return true;
    return s1.lower() > 1.0 || box.u0 + box.du < 0.0 || box.v0 + box.dv < 0.0 ||
           below(m.light1, first.event, b.entering1 || first.event == Event::reflection) ||
           (first.event == Event::reflection && !(m.geo1.upper() > 0.0)) ||
           !(m.tau1.upper() > 0.0) ||
           below(m.in2, second.event, b.entering2 || second.event == Event::reflection) ||
           (second.event == Event::reflection && !(m.geo2.upper() > 0.0)) ||
           !(m.tau2.upper() > 0.0) || (!two_sided && !(m.facing.upper() > 0.0)) ||
           m.u2.upper() < 0.0 || m.v2.upper() < 0.0 || m.w2.upper() < 0.0;
}

template <class S>
void fill_values(TwoVertexBoxImage& m, const Chain<S>& c) {
    using detail::part;
    m.u2 = part(c.u2);
    m.v2 = part(c.v2);
    m.w2 = part(c.w2);
    m.u3 = part(c.u3);
    m.v3 = part(c.v3);
    m.light1 = part(c.light1);
    m.geo1 = part(c.geo1);
    m.tau1 = part(c.tau1);
    m.in2 = part(c.in2);
    m.geo2 = part(c.geo2);
    m.tau2 = part(c.tau2);
    m.facing = part(c.facing);
    m.k1 = part(c.k1);
    m.k2 = part(c.k2);
    m.kappa2 = part(c.hit2.kappa);
    m.u2_hat = part(c.hit2.a);
    m.v2_hat = part(c.hit2.b);
    m.w2_hat = part(c.hit2.c);
    m.tau1_hat = part(c.hit2.tau);
    m.kappa3 = part(c.hit3.kappa);
    m.u3_hat = part(c.hit3.a);
    m.v3_hat = part(c.hit3.b);
    m.tau2_hat = part(c.hit3.tau);
}

void tighten(Interval& natural, const Dual<Interval>& q, const Interval& at_mid,
             const Interval* span) {
    Dual<Interval> t = q;
    t.v = natural;
    detail::tighten(t, at_mid, span);
    natural = t.v;
}

}  // namespace

TwoVertexBranches two_vertex_branches(const ChainVertex& first, const ChainVertex& second) {
    TwoVertexBranches b;
    for (int e1 = 1; e1 >= 0; --e1) {
        if (!e1 && first.event == Event::reflection)
            continue;
        for (int e2 = 1; e2 >= 0; --e2) {
            if (!e2 && second.event == Event::reflection)
                continue;
            b.items[b.count++] = TwoVertexBranch{e1 == 1, e2 == 1};
        }
    }
    return b;
}

TwoVertexPoint evaluate_two_vertex(const ChainVertex& first, const ChainVertex& second,
                                   const Vec3& light, const geometry::Receiver& receiver,
                                   double u1, double v1, bool receiver_two_sided) {
    return point_of(first, second, light, receiver, u1, v1, {}, true, receiver_two_sided);
}

TwoVertexPoint evaluate_two_vertex_on(const ChainVertex& first, const ChainVertex& second,
                                      const Vec3& light, const geometry::Receiver& receiver,
                                      double u1, double v1, TwoVertexBranch branch,
                                      bool receiver_two_sided) {
    if (first.event == Event::reflection)
        branch.entering1 = true;
    if (second.event == Event::reflection)
        branch.entering2 = true;
    return point_of(first, second, light, receiver, u1, v1, branch, false, receiver_two_sided);
}

TwoVertexBoxImage evaluate_two_vertex_box(const ChainVertex& first, const ChainVertex& second,
                                          const Vec3& light, const geometry::Receiver& receiver,
                                          const bounds::Box& box, TwoVertexBranch branch,
                                          bool receiver_two_sided) {
    using DI = Dual<Interval>;
    const DI u{Interval(box.u0, box.u0 + box.du), Interval(1.0), Interval(0.0)};
    const DI v{Interval(box.v0, box.v0 + box.dv), Interval(0.0), Interval(1.0)};
    // The chain at the box midpoint first: its values centre the mean value forms of the
    // intermediates (detail::chain) and feed the Krawczyk test.
    TwoVertexBoxImage m;
    m.u_mid = box.u0 + 0.5 * box.du;
    m.v_mid = box.v0 + 0.5 * box.dv;
    const Chain<Interval> cm = detail::chain(first, second, light, receiver, Interval(m.u_mid),
                                             Interval(m.v_mid), branch, false);
    const Interval span[2] = {u.v - m.u_mid, v.v - m.v_mid};
    const Chain<DI> c = detail::chain(first, second, light, receiver, u, v, branch, false,
                                      cm.defined ? &cm : nullptr, span);
    if (!c.defined || degenerate(first, second, receiver)) {
        m.empty = m.undefined = true;
        return m;
    }
    fill_values(m, c);
    if (cm.defined) {
        m.u3_mid = cm.u3;
        m.v3_mid = cm.v3;
        tighten(m.light1, c.light1, cm.light1, span);
        tighten(m.geo1, c.geo1, cm.geo1, span);
        tighten(m.in2, c.in2, cm.in2, span);
        tighten(m.geo2, c.geo2, cm.geo2, span);
        tighten(m.facing, c.facing, cm.facing, span);
        tighten(m.kappa2, c.hit2.kappa, cm.hit2.kappa, span);
        tighten(m.u2_hat, c.hit2.a, cm.hit2.a, span);
        tighten(m.v2_hat, c.hit2.b, cm.hit2.b, span);
        tighten(m.w2_hat, c.hit2.c, cm.hit2.c, span);
        tighten(m.tau1_hat, c.hit2.tau, cm.hit2.tau, span);
        tighten(m.kappa3, c.hit3.kappa, cm.hit3.kappa, span);
        tighten(m.u3_hat, c.hit3.a, cm.hit3.a, span);
        tighten(m.v3_hat, c.hit3.b, cm.hit3.b, span);
        tighten(m.tau2_hat, c.hit3.tau, cm.hit3.tau, span);
    }
    m.du2[0] = c.u2.du;
    m.du2[1] = c.u2.dv;
    m.dv2[0] = c.v2.du;
    m.dv2[1] = c.v2.dv;
    m.du3[0] = c.u3.du;
    m.du3[1] = c.u3.dv;
    m.dv3[0] = c.v3.du;
    m.dv3[1] = c.v3.dv;
    m.det = m.du3[0] * m.dv3[1] - m.du3[1] * m.dv3[0];
    m.empty = surely_inadmissible(m, first, second, branch, receiver_two_sided, box);
    return m;
}

TwoVertexBoxImage evaluate_two_vertex_box_values(const ChainVertex& first,
                                                 const ChainVertex& second, const Vec3& light,
                                                 const geometry::Receiver& receiver,
                                                 const bounds::Box& box, TwoVertexBranch branch,
                                                 bool receiver_two_sided) {
    const Interval u(box.u0, box.u0 + box.du), v(box.v0, box.v0 + box.dv);
    const Chain<Interval> c =
        detail::chain(first, second, light, receiver, u, v, branch, false);
    TwoVertexBoxImage m;
    m.du2[0] = m.du2[1] = m.dv2[0] = m.dv2[1] = entire();
    m.du3[0] = m.du3[1] = m.dv3[0] = m.dv3[1] = m.det = entire();
    if (!c.defined || degenerate(first, second, receiver)) {
        m.empty = m.undefined = true;
        return m;
    }
    fill_values(m, c);
    m.empty = surely_inadmissible(m, first, second, branch, receiver_two_sided, box);
    return m;
}

}  // namespace caustics::solve
