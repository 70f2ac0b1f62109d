// SPDX-License-Identifier: Apache-2.0
#include "common/bounds/pair_box.h"

#include <algorithm>
#include <cmath>

namespace caustics::bounds::pair_detail {
namespace {

using math::Interval;
using math::Taylor1;
using D = solve::detail::Dual<Taylor1>;

bool finite(const Interval& a) {
    return !a.is_empty() && std::isfinite(a.lower()) && std::isfinite(a.upper());
}

double round_up(double v) { return math::next_up(math::next_up(v)); }
double round_down(double v) { return math::next_down(math::next_down(v)); }

// Box side below which a box with an unbounded (u2, v2) model is not split for
// efficiency reasons (see `stuck` below).
constexpr double k_stuck_box_size = 1.0 / 64.0;

double clipped_length(const Interval& r) {
    return std::max(0.0, std::min(1.0, r.upper()) - std::max(0.0, r.lower()));
}

// Lower and upper bounds of r = |x1 - pL| on the box: the components of x1 - pL are
// affine in (u, v), so their natural ranges are exact up to rounding; r >= h too.
void light_distance(const PairSetup& p, const Interval& u, const Interval& v, double h,
                    double* r_min, double* r_max) {
    const SpecularTriangle& t = p.first;
    Interval lo2(0.0), hi2(0.0);
    for (int k = 0; k < 3; ++k) {
        const Interval c = (Interval(t.p0[k]) - p.light[k]) + u * t.e1[k] + v * t.e2[k];
        const Interval sq = solve::detail::square(c);
        lo2 += Interval(sq.lower());
        hi2 += Interval(sq.upper());
    }
    *r_min = std::max(h, round_down(std::sqrt(std::max(0.0, lo2.lower()))));
    *r_max = round_up(std::sqrt(hi2.upper()));
}

// True when no point of the box has (u2, v2) in T2 (within k_inside_slack), decided in
// homogeneous form, which stays tight where k2 nears 0 (d1 almost parallel to T2's plane:
// u2, v2 themselves are then unbounded on the box). With sigma = sign(k2) and s the
// slack, a point in T2 has sigma k2 > 0 and sigma (x + s k2) >= 0 for x = u2_hat, v2_hat,
// w2_hat = k2 - u2_hat - v2_hat; the box is outside when both signs sigma fail.
bool outside_second(const PairValues<D>& f) {
    const Taylor1 slack_k2 = f.k2.v * k_inside_slack;
    const Interval k2 = math::range(f.k2.v);
    const Interval a = math::range(f.u2_hat.v + slack_k2);
    const Interval b = math::range(f.v2_hat.v + slack_k2);
    const Interval c = math::range(((f.k2.v - f.u2_hat.v) - f.v2_hat.v) + slack_k2);
    if (k2.is_empty() || a.is_empty() || b.is_empty() || c.is_empty())
        return false;  // no information (the value tests above decide)
    const auto impossible = [&](double sigma) {
        const auto negative = [&](const Interval& x) {
            return sigma > 0.0 ? x.upper() < 0.0 : x.lower() > 0.0;
        };
        const bool k2_wrong = sigma > 0.0 ? k2.upper() <= 0.0 : k2.lower() >= 0.0;
        return k2_wrong || negative(a) || negative(b) || negative(c);
    };
    return impossible(1.0) && impossible(-1.0);
}

}  // namespace

InjectivityTest injectivity_test_of(const math::Taylor1 j[2][2]) {
    InjectivityTest t;
    for (int r = 0; r < 2; ++r)
        for (int k = 0; k < 2; ++k)
            t.m[r][k] = j[r][k].c;
    const Interval det_m =
        Interval(t.m[0][0]) * Interval(t.m[1][1]) - Interval(t.m[1][0]) * Interval(t.m[0][1]);
    t.det_sign = det_m.lower() > 0.0 ? 1 : (det_m.upper() < 0.0 ? -1 : 0);
    return t;
}

InjectivityTest injectivity_test_at_centre(const PairSetup& setup, const Box& box) {
    using DD = solve::detail::Dual<double>;
    const PairValues<DD> g = evaluate_pair(setup, DD{box.u0 + 0.5 * box.du, 1.0, 0.0},
                                           DD{box.v0 + 0.5 * box.dv, 0.0, 1.0});
    const Taylor1 j[2][2] = {{math::taylor_constant(g.u3.du), math::taylor_constant(g.u3.dv)},
                             {math::taylor_constant(g.v3.du), math::taylor_constant(g.v3.dv)}};
    for (const auto& row : j)
        for (const Taylor1& x : row)
            if (!std::isfinite(x.c))
                return {};
    return injectivity_test_of(j);
}

namespace {

bool jacobian_finite(const math::Taylor1 j[2][2]) {
    for (int r = 0; r < 2; ++r)
        for (int k = 0; k < 2; ++k)
            if (!finite(math::range(j[r][k])))
                return false;  // undefined somewhere on the box (or unbounded)
    return true;
}

}  // namespace

bool passes_convex(const InjectivityTest& t, const math::Taylor1 j[2][2]) {
    if (t.det_sign == 0 || !jacobian_finite(j))
        return false;
    // M = sign(det J0) adj(J0), K = M J; sym(K) > 0 iff K00 > 0, K11 > 0 and
    // 4 K00 K11 - (K01 + K10)^2 > 0.
    const double s = t.det_sign;
    const double m00 = s * t.m[1][1], m01 = -s * t.m[0][1];
    const double m10 = -s * t.m[1][0], m11 = s * t.m[0][0];
    const Taylor1 k00 = j[0][0] * m00 + j[1][0] * m01;
    const Taylor1 k01 = j[0][1] * m00 + j[1][1] * m01;
    const Taylor1 k10 = j[0][0] * m10 + j[1][0] * m11;
    const Taylor1 k11 = j[0][1] * m10 + j[1][1] * m11;
    if (!(math::range(k00).lower() > 0.0) || !(math::range(k11).lower() > 0.0))
        return false;
    const Taylor1 off = k01 + k10;
    return math::range(k00 * k11 * 4.0 - off * off).lower() > 0.0;
}

bool passes_rectangle(const InjectivityTest& t, const math::Taylor1 j[2][2]) {
    if (t.det_sign == 0 || !jacobian_finite(j))
        return false;
    const Interval det = math::range(j[0][0] * j[1][1] - j[0][1] * j[1][0]);
    if (!(t.det_sign > 0 ? det.lower() > 0.0 : det.upper() < 0.0))
        return false;
    const Interval k00 = math::range(j[0][0] * t.m[0][0] + j[1][0] * t.m[1][0]);
    if (!(k00.lower() > 0.0))
        return false;
    const Interval k11 = math::range(j[0][1] * t.m[0][1] + j[1][1] * t.m[1][1]);
    return k11.lower() > 0.0;
}

namespace {

// The box on its own (J0 from its own enclosure). The box meets the triangle here.
bool certified_alone(const math::Taylor1 j[2][2]) {
    const InjectivityTest t = injectivity_test_of(j);
    return passes_rectangle(t, j) || passes_convex(t, j);
}

}  // namespace

namespace {

// The composite map on the box, widened by one ulp (children's corners are rounded
// sums): Taylor models of every quantity and of its (u1, v1)-derivatives.
PairValues<D> evaluate_box(const PairSetup& setup, const Box& box, Interval* u, Interval* v) {
    *u = Interval(math::next_down(box.u0), math::next_up(box.u0 + box.du));
    *v = Interval(math::next_down(box.v0), math::next_up(box.v0 + box.dv));
    const Taylor1 one = math::taylor_constant(1.0), zero = math::taylor_constant(0.0);
    return evaluate_pair(setup,
                         D{math::taylor_variable(u->lower(), u->upper(), true), one, zero},
                         D{math::taylor_variable(v->lower(), v->upper(), false), zero, one});
}

}  // namespace

bool jacobian_on_box(const PairSetup& setup, const Box& box, math::Taylor1 out[2][2]) {
    Interval u, v;
    const PairValues<D> f = evaluate_box(setup, box, &u, &v);
    out[0][0] = f.u3.du;
    out[0][1] = f.u3.dv;
    out[1][0] = f.v3.du;
    out[1][1] = f.v3.dv;
    return !f.clamped;
}

PairBoxVerdict analyze_pair_box(const PairSetup& setup, const Box& box, const PairConstants& pc,
                                const BoundParams& params, bool try_certify) {
    PairBoxVerdict out;
    Interval u, v;
    const PairValues<D> f = evaluate_box(setup, box, &u, &v);
    // Jacobian d(u3, v3) / d(u1, v1) on the box (also for discarded boxes: a pending
    // injectivity certificate of an ancestor needs it on every part of its box).
    const Taylor1 j[2][2] = {{f.u3.du, f.u3.dv}, {f.v3.du, f.v3.dv}};
    for (int r = 0; r < 2; ++r)
        for (int k = 0; k < 2; ++k)
            out.jacobian[r][k] = j[r][k];
    out.jacobian_whole_box = !f.clamped;
    if (box.u0 + box.v0 > 1.0)
        return out;  // beyond u1 + v1 = 1
    const bool can_split = box.du > params.min_box;
    // ---- validity signs: discard if one is < 0 on the whole box ----
    for (int k = 0; k < f.sign_count; ++k) {
        const Interval s = math::range(f.sign[k].v);
        if (s.is_empty() || s.upper() < 0.0)
            return out;
        if (!(s.lower() > 0.0))
            out.flags.sign_ambiguous = true;
    }
    if (box.du * box.dv < params.sign_split_min_area)
        out.flags.sign_ambiguous = false;  // kept whole: conservative
    // ---- (u2, v2) in T2 ----
    const Interval u2 = math::range(f.u2.v), v2 = math::range(f.v2.v);
    const Interval w2 = math::range(f.w2.v);
    if (u2.is_empty() || v2.is_empty() || w2.is_empty() || u2.upper() < -k_inside_slack ||
        v2.upper() < -k_inside_slack || w2.upper() < -k_inside_slack)
        return out;
    if (outside_second(f))
        return out;
    const double tau = params.tolerance;
    const bool overshoot_second = !finite(u2) || !finite(v2) || u2.lower() < -tau ||
                                  v2.lower() < -tau || w2.lower() < -tau;
    // ---- receiver position ----
    out.u3 = math::range(f.u3.v);
    out.v3 = math::range(f.v3.v);
    if (out.u3.is_empty() || out.v3.is_empty())
        return out;
    // Where k3 may vanish (d2 parallel to the receiver somewhere), the reciprocal
    // k3 / num of a one-signed numerator still bounds the coordinate (as single bounce,
    // ALGORITHM-precompute §5.5): entirely < 1 means u3 < 0 or u3 > 1 (off the receiver);
    // one-signed means u3 = 1 / (k3 / num) is bounded.
    for (int k = 0; k < 2; ++k) {
        Interval& coord = k == 0 ? out.u3 : out.v3;
        if (finite(coord))
            continue;
        const Taylor1& num = k == 0 ? f.u3_num.v : f.v3_num.v;
        const Interval num_range = math::range(num);
        if (!finite(num_range) || !(num_range.lower() > 0.0 || num_range.upper() < 0.0))
            continue;
        const Interval inv = math::range(f.k3.v / num);
        if (!finite(inv))
            continue;
        if (inv.upper() < 1.0)
            return out;  // off the receiver wherever the plane is hit
        if (inv.lower() > 0.0 || inv.upper() < 0.0)
            coord = Interval(1.0) / inv;
    }
    const bool resolved = finite(out.u3) && finite(out.v3);
    if (resolved && (out.u3.upper() < 0.0 || out.u3.lower() > 1.0 || out.v3.upper() < 0.0 ||
                     out.v3.lower() > 1.0))
        return out;  // off the receiver
    out.flags.position_unresolved = !resolved;
    const bool overshoot_receiver =
        resolved && (out.u3.lower() < -tau || out.u3.upper() > 1.0 + tau ||
                     out.v3.lower() < -tau || out.v3.upper() > 1.0 + tau);
    const bool overshoot_first = box.u0 + box.du + box.v0 + box.dv > 1.0 + tau;
    // ---- irradiance: det J = u3_u v3_v - u3_v v3_u ----
    const Interval det = math::range(j[0][0] * j[1][1] - j[0][1] * j[1][0]);
    const bool det_definite = finite(det) && (det.lower() > 0.0 || det.upper() < 0.0);
    // A small box whose (u2, v2) model is unbounded (d1 nearly parallel to T2's plane
    // somewhere in it) had (u2, v2) clamped to T2: its position bound is conservative but
    // wide and its derivatives stay unbounded at any depth, so it is not split for the
    // overshoot or the irradiance ratio (both splits are for efficiency only; the sign
    // and resolution splits stay). Measured on slab.obj candidates: without this, such
    // regions took up to 2.3 s per pair at depth 14.
    const bool stuck = f.clamped && box.du <= k_stuck_box_size;
    const bool overshoot = !stuck && (overshoot_second || overshoot_receiver);
    if (out.flags.sign_ambiguous || overshoot || overshoot_first || !resolved) {
        if (can_split) {
            out.action = BoxAction::split;
            // Certify before splitting, so the box's leaves share one sub-domain.
            out.certified = try_certify && !f.clamped && det_definite && certified_alone(j);
            return out;
        }
        if (!resolved)
            out.u3 = out.v3 = Interval(0.0, 1.0);  // whole receiver
    }
    out.value = k_unbounded;
    out.flags.irradiance_unbounded = true;
    if (det_definite) {
        const double det_min = std::min(std::fabs(det.lower()), std::fabs(det.upper()));
        const double det_max = std::max(std::fabs(det.lower()), std::fabs(det.upper()));
        double r_min = 0.0, r_max = 0.0;
        light_distance(setup, u, v, pc.plane_distance, &r_min, &r_max);
        const double k = round_up(pc.plane_distance * pc.area_ratio);
        const double r3 = round_down(round_down(r_min * r_min) * r_min);
        const double e = round_up(k / round_down(r3 * det_min));
        if (r3 > 0.0 && std::isfinite(e) && e < k_unbounded) {
            out.value = e;
            out.flags.irradiance_unbounded = false;
            const double r3_max = round_up(round_up(r_max * r_max) * r_max);
            out.value_min = k / (r3_max * det_max);  // drives alpha only
            if (!std::isfinite(out.value_min) || out.value_min < 0.0)
                out.value_min = 0.0;
            out.certified = try_certify && !f.clamped && certified_alone(j);
        }
    }
    const double area = clipped_length(out.u3) * clipped_length(out.v3);
    const double ratio = out.value / std::max(out.value_min, params.min_irradiance_floor);
    out.action = (ratio > params.alpha && area > params.sigma && can_split && !stuck)
                     ? BoxAction::split
                     : BoxAction::leaf;
    return out;
}

}  // namespace caustics::bounds::pair_detail
