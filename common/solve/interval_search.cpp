// SPDX-License-Identifier: Apache-2.0
// The rigorous interval search (interval_search.h): breadth-first exclusion of (u, v)
// boxes, Krawczyk isolation, Newton polish.
#include "common/solve/interval_search.h"

#include <algorithm>
#include <cmath>

namespace caustics::solve::detail {
namespace {

bool sign_possible(const Interval& x, int sign) {
    return sign == 0 || (sign > 0 ? x.upper() > 0.0 : x.lower() < 0.0);
}

// Interval exclusion: a root needs r0 = r1 = 0 and the strict side signs.
bool may_hold_root(const Eval<Interval>& e, const SideRule& rule) {
    return e.r0.contains(0.0) && e.r1.contains(0.0) &&
           sign_possible(e.light_side, rule.light_side) &&
           sign_possible(e.out_side, rule.out_side) &&
           sign_possible(e.g_side, rule.g_side);
}

bool finite(const Interval& x) {
    return std::isfinite(x.lower()) && std::isfinite(x.upper());
}

enum class Krawczyk { unknown, excluded, unique };

// Krawczyk operator (Krawczyk 1969; Moore, Kearfott & Cloud 2009, §8.2):
//   K(X) = m - Y F(m) + (I - Y J(X)) (X - m),  Y = mid(J(X))^-1.
// Every root in X lies in K(X); K(X) in int(X) proves exactly one root in X.
// fj: the Dual<Interval> evaluation on the box (the interval Jacobian J(X)).
Krawczyk krawczyk(const Problem& p, const Box& b, const Eval<Dual<Interval>>& fj,
                  Start& start) {
    const double half = 0.5 * b.side;
    const std::array<double, 2> m{b.u0 + half, b.v0 + half};
    const std::array<Interval, 2> x{Interval(b.u0, b.u0 + b.side),
                                    Interval(b.v0, b.v0 + b.side)};
    const Eval<Interval> fm = detail::evaluate(p, Interval(m[0]), Interval(m[1]));
    const std::array<Interval, 4> j{fj.r0.du, fj.r0.dv, fj.r1.du, fj.r1.dv};
    for (const Interval& e : j)
        if (e.is_empty() || !finite(e))
            return Krawczyk::unknown;
    if (fm.r0.is_empty() || fm.r1.is_empty())
        return Krawczyk::unknown;
    const double a = j[0].midpoint(), bb = j[1].midpoint();
    const double c = j[2].midpoint(), d = j[3].midpoint();
    const double det = a * d - bb * c;
    if (!(std::fabs(det) > 0.0) || !std::isfinite(det))
        return Krawczyk::unknown;
    const std::array<double, 4> y{d / det, -bb / det, -c / det, a / det};
    const std::array<Interval, 2> f{fm.r0, fm.r1};
    const Interval dx(-half, half);  // X_j - m_j, exact
    bool inside = true;
    for (int i = 0; i < 2; ++i) {
        const double yi0 = y[static_cast<std::size_t>(2 * i)];
        const double yi1 = y[static_cast<std::size_t>(2 * i + 1)];
        Interval k = m[static_cast<std::size_t>(i)] - (yi0 * f[0] + yi1 * f[1]);
        for (int jj = 0; jj < 2; ++jj) {
            const Interval yj = yi0 * j[static_cast<std::size_t>(jj)] +
                                yi1 * j[static_cast<std::size_t>(2 + jj)];
            k += ((i == jj ? 1.0 : 0.0) - yj) * dx;
        }
        const Interval& xi = x[static_cast<std::size_t>(i)];
        if (math::intersect(k, xi).is_empty())
            return Krawczyk::excluded;
        inside = inside && k.lower() > xi.lower() && k.upper() < xi.upper();
    }
    if (inside)
        start.y = y;
    return inside ? Krawczyk::unique : Krawczyk::unknown;
}

// The natural interval extension on a box is the value part of its Dual<Interval>
// evaluation (the same operations on the same intervals).
Eval<Interval> values(const Eval<Dual<Interval>>& e) {
    return {e.r0.v, e.r1.v, e.light_side.v, e.out_side.v, e.g_side.v};
}

// Boxes larger than this side get the Dual<Interval> evaluation at once and take the
// natural exclusion from its value part: on them the natural test alone almost never
// excludes (recorded plane and pool lookups, issue 10), so a separate natural
// evaluation first would be wasted work; smaller boxes try the cheaper one first.
constexpr double k_dual_first_side = 0.25;

}  // namespace

std::vector<Start> interval_search(const Problem& p, const SideRule& rule,
                                   const SolveOptions& options, SolveStats& st,
                                   bool skip_square) {
    std::vector<Start> starts;
    std::vector<Box> level, next;
    if (skip_square)  // its four quarters, unexamined: they cover the square
        for (int q = 0; q < 4; ++q)
            level.push_back(Box{0.5 * (q & 1), 0.5 * (q >> 1), 0.5});
    else
        level.push_back(Box{});
    std::size_t used = 0;
    while (!level.empty()) {
        next.clear();
        for (const Box& b : level) {
            const double half = 0.5 * b.side;
            Start s{b.u0 + half, b.v0 + half, false, b, {}};
            if (used >= options.max_boxes) {
                st.work_exceeded = true;
                ++st.leaves;
                starts.push_back(s);
                continue;
            }
            ++used;
            ++st.boxes;
            if (b.u0 + b.v0 > 1.0 + options.inside_slack) {
                ++st.excluded;
                continue;
            }
            using DI = Dual<Interval>;
            const Interval bu(b.u0, b.u0 + b.side), bv(b.v0, b.v0 + b.side);
            const bool dual_first = b.side > k_dual_first_side;
            Eval<DI> fj;
            if (dual_first)
                fj = detail::evaluate(p, DI{bu, Interval(1.0), Interval(0.0)},
                                      DI{bv, Interval(0.0), Interval(1.0)});
            if (!may_hold_root(dual_first ? values(fj) : detail::evaluate(p, bu, bv), rule)) {
                ++st.excluded;
                continue;
            }
            if (!dual_first)
                fj = detail::evaluate(p, DI{bu, Interval(1.0), Interval(0.0)},
                                      DI{bv, Interval(0.0), Interval(1.0)});
            const Krawczyk k = krawczyk(p, b, fj, s);
            if (k == Krawczyk::excluded) {
                ++st.excluded;
            } else if (k == Krawczyk::unique) {
                ++st.isolated;
                s.isolated = true;
                starts.push_back(s);
            } else if (b.side <= options.min_box_size) {
                ++st.leaves;
                starts.push_back(s);
            } else {
                for (int q = 0; q < 4; ++q)
                    next.push_back(Box{b.u0 + (q & 1) * half, b.v0 + (q >> 1) * half,
                                       half});
            }
        }
        std::swap(level, next);
    }
    return starts;
}

// Newton on F(u, v) = 0 with the exact (dual-number) Jacobian; an isolated start falls
// back to the simplified iteration x <- x - Y F(x), a contraction on its box.
std::optional<std::array<double, 2>> newton(const Problem& p, const Start& s,
                                            int max_iterations) {
    using D = Dual<double>;
    std::array<double, 2> x{s.u, s.v};
    double last = 1.0;
    for (int it = 0; it < max_iterations && last > 1e-15; ++it) {
        const Eval<D> e = detail::evaluate(p, D{x[0], 1.0, 0.0}, D{x[1], 0.0, 1.0});
        const double det = e.r0.du * e.r1.dv - e.r0.dv * e.r1.du;
        if (!(std::fabs(det) > 0.0) || !std::isfinite(det))
            break;
        const double su = (e.r1.dv * e.r0.v - e.r0.dv * e.r1.v) / det;
        const double sv = (e.r0.du * e.r1.v - e.r1.du * e.r0.v) / det;
        x[0] -= su;
        x[1] -= sv;
        last = std::max(std::fabs(su), std::fabs(sv));
        if (!(std::fabs(x[0]) < 10.0 && std::fabs(x[1]) < 10.0))
            break;
    }
    if (last <= 1e-10)
        return x;
    if (!s.isolated)
        return std::nullopt;
    x = {s.u, s.v};
    for (int it = 0; it < 50 * max_iterations; ++it) {
        const Eval<double> e = detail::evaluate(p, x[0], x[1]);
        const double su = s.y[0] * e.r0 + s.y[1] * e.r1;
        const double sv = s.y[2] * e.r0 + s.y[3] * e.r1;
        x[0] -= su;
        x[1] -= sv;
        if (std::max(std::fabs(su), std::fabs(sv)) <= 1e-15)
            return x;
    }
    return x;  // the trace test decides
}


}  // namespace caustics::solve::detail
