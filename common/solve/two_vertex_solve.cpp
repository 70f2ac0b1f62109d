// SPDX-License-Identifier: Apache-2.0
// All two-vertex paths of an ordered triangle pair to a receiver point
// (two_vertex_solve.h): per branch, whole-square exclusion, the breadth-first interval
// search with Krawczyk isolation, Newton, forward-trace acceptance.
#include "common/solve/two_vertex_solve.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include <glm/geometric.hpp>

#include "common/geometry/triangle.h"

namespace caustics::solve {
namespace {

using math::Interval;

// One branch's root problem F(u1, v1) = (u3 - tu, v3 - tv) = 0.
struct Problem {
    const ChainVertex& first;
    const ChainVertex& second;
    const Vec3& light;
    const geometry::Receiver& receiver;
    double tu, tv;
    TwoVertexBranch branch;
    bool two_sided;
};

struct Start {
    double u = 0, v = 0;
    bool isolated = false;
    std::array<double, 4> y{};  // Krawczyk preconditioner (isolated boxes)
    bool leaf = false;          // an unresolved leaf: Newton stays near its box
    bounds::Box box;
};

TwoVertexBoxImage image(const Problem& p, const bounds::Box& b, bool with_derivatives) {
    return with_derivatives
               ? evaluate_two_vertex_box(p.first, p.second, p.light, p.receiver, b, p.branch,
                                         p.two_sided)
               : evaluate_two_vertex_box_values(p.first, p.second, p.light, p.receiver, b,
                                                p.branch, p.two_sided);
}

// Exclusion: no admissible point of the branch, or the target outside the u3 / v3 image.
bool may_hold_root(const Problem& p, const TwoVertexBoxImage& m) {
    // Also homogeneously: u3_hat - tu kappa3 = v3_hat - tv kappa3 = 0 at a root.
    return !m.empty && m.u3.contains(p.tu) && m.v3.contains(p.tv) &&
           (m.u3_hat - p.tu * m.kappa3).contains(0.0) &&
           (m.v3_hat - p.tv * m.kappa3).contains(0.0);
}

bool finite(const Interval& x) {
    return !x.is_empty() && std::isfinite(x.lower()) && std::isfinite(x.upper());
}

enum class Krawczyk { unknown, excluded, unique };

// Krawczyk operator (Moore, Kearfott & Cloud 2009, §8.2), as interval_search.cpp:
//   K(X) = m - Y F(m) + (I - Y J(X)) (X - m),  Y = mid(J(X))^-1;
// every root in X lies in K(X), K(X) in int(X) proves exactly one. J(X) finite means the
// branch's map is defined and C^1 on all of X (two_vertex_solve.h), which the mean value
// argument behind K needs.
Krawczyk krawczyk(const Problem& p, const bounds::Box& b, const TwoVertexBoxImage& fj,
                  Start& start) {
    const std::array<double, 2> m{fj.u_mid, fj.v_mid};
    const std::array<Interval, 4> j{fj.du3[0], fj.du3[1], fj.dv3[0], fj.dv3[1]};
    for (const Interval& e : j)
        if (!finite(e))
            return Krawczyk::unknown;
    if (!finite(fj.u3_mid) || !finite(fj.v3_mid))
        return Krawczyk::unknown;
    const double a = j[0].midpoint(), bb = j[1].midpoint();
    const double c = j[2].midpoint(), d = j[3].midpoint();
    const double det = a * d - bb * c;
    if (!(std::fabs(det) > 0.0) || !std::isfinite(det))
        return Krawczyk::unknown;
    const std::array<double, 4> y{d / det, -bb / det, -c / det, a / det};
    const std::array<Interval, 2> f{fj.u3_mid - p.tu, fj.v3_mid - p.tv};
    const std::array<Interval, 2> x{Interval(b.u0, b.u0 + b.du), Interval(b.v0, b.v0 + b.dv)};
    const std::array<Interval, 2> dx{x[0] - m[0], x[1] - m[1]};
    bool inside = true;
    for (std::size_t i = 0; i < 2; ++i) {
        const double yi0 = y[2 * i], yi1 = y[2 * i + 1];
        Interval k = m[i] - (yi0 * f[0] + yi1 * f[1]);
        for (std::size_t jj = 0; jj < 2; ++jj) {
            const Interval yj = yi0 * j[jj] + yi1 * j[2 + jj];
            k += ((i == jj ? 1.0 : 0.0) - yj) * dx[jj];
        }
        if (math::intersect(k, x[i]).is_empty())
            return Krawczyk::excluded;
        inside = inside && k.lower() > x[i].lower() && k.upper() < x[i].upper();
    }
    if (inside)
        start.y = y;
    return inside ? Krawczyk::unique : Krawczyk::unknown;
}

// Boxes larger than this side get the derivative image at once (the value image alone
// rarely excludes them); smaller ones try the cheaper value image first.
constexpr double k_dual_first_side = 0.25;

// Breadth-first exclusion / isolation of `level` (boxes covering the branch's domain).
std::vector<Start> search(const Problem& p, std::vector<bounds::Box> level,
                          const TwoVertexSolveOptions& o, TwoVertexSolveStats& st) {
    std::vector<Start> starts;
    std::vector<bounds::Box> next;
    std::size_t used = 0;
    while (!level.empty()) {
        next.clear();
        for (const bounds::Box& b : level) {
            Start s{b.u0 + 0.5 * b.du, b.v0 + 0.5 * b.dv, false, {}, true, b};
            if (used >= o.max_boxes) {
                st.work_exceeded = true;
                ++st.leaves;
                starts.push_back(s);
                continue;
            }
            ++used;
            ++st.boxes;
            if (b.u0 + b.v0 > 1.0 + o.inside_slack) {
                ++st.excluded;
                continue;
            }
            const bool dual_first = b.du > k_dual_first_side;
            TwoVertexBoxImage fj;
            if (dual_first)
                fj = image(p, b, true);
            if (!may_hold_root(p, dual_first ? fj : image(p, b, false))) {
                ++st.excluded;
                continue;
            }
            if (!dual_first)
                fj = image(p, b, true);
            const Krawczyk k = krawczyk(p, b, fj, s);
            if (k == Krawczyk::excluded) {
                ++st.excluded;
            } else if (k == Krawczyk::unique) {
                ++st.isolated;
                s.isolated = true;
                s.leaf = false;
                starts.push_back(s);
            } else if (b.du <= o.min_box_size) {
                ++st.leaves;
                starts.push_back(s);
            } else {
                const double h = 0.5 * b.du;
                for (int q = 0; q < 4; ++q)
                    next.push_back(bounds::Box{b.u0 + (q & 1) * h, b.v0 + (q >> 1) * h, h, h});
            }
        }
        std::swap(level, next);
    }
    return starts;
}

// Newton on F = 0 with the dual-number Jacobian; an isolated start falls back to the
// simplified iteration x <- x - Y F(x) (a contraction on its box).
std::optional<std::array<double, 2>> newton(const Problem& p, const Start& s, int iterations,
                                            const bounds::Box* leash = nullptr) {
    std::array<double, 2> x{s.u, s.v};
    double last = 1.0;
    for (int it = 0; it < iterations && last > 1e-15; ++it) {
        if (leash && !(x[0] >= leash->u0 && x[0] <= leash->u0 + leash->du &&
                       x[1] >= leash->v0 && x[1] <= leash->v0 + leash->dv))
            return std::nullopt;  // a root out there lies in another start's box
        const TwoVertexPoint e = evaluate_two_vertex_on(p.first, p.second, p.light, p.receiver,
                                                        x[0], x[1], p.branch, p.two_sided);
        if (!e.defined || !(std::fabs(e.det) > 0.0))
            break;
        const double f0 = e.u3 - p.tu, f1 = e.v3 - p.tv;
        const double su = (e.dv3[1] * f0 - e.du3[1] * f1) / e.det;
        const double sv = (e.du3[0] * f1 - e.dv3[0] * f0) / e.det;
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
    for (int it = 0; it < 50 * iterations; ++it) {
        const TwoVertexPoint e = evaluate_two_vertex_on(p.first, p.second, p.light, p.receiver,
                                                        x[0], x[1], p.branch, p.two_sided);
        if (!e.defined)
            return std::nullopt;
        const double f0 = e.u3 - p.tu, f1 = e.v3 - p.tv;
        const double su = s.y[0] * f0 + s.y[1] * f1, sv = s.y[2] * f0 + s.y[3] * f1;
        x[0] -= su;
        x[1] -= sv;
        if (std::max(std::fabs(su), std::fabs(sv)) <= 1e-15)
            break;
    }
    return x;  // the trace test decides
}

// A leaf's Newton iteration stays within k_leash box sides of the leaf.
constexpr double k_leash = 8.0;

bool same_triangle(const bounds::SpecularTriangle& a, const bounds::SpecularTriangle& b) {
    return a.p0 == b.p0 && a.e1 == b.e1 && a.e2 == b.e2 && a.n0 == b.n0 && a.dn1 == b.dn1 &&
           a.dn2 == b.dn2;
}

// Forward-trace acceptance of a root (its own branch from its signs).
std::optional<TwoVertexPath> accept(const Problem& p, const std::array<double, 2>& x,
                                    const Vec3& target, const TwoVertexSolveOptions& o) {
    const TwoVertexPoint e =
        evaluate_two_vertex(p.first, p.second, p.light, p.receiver, x[0], x[1], p.two_sided);
    const double sl = o.inside_slack;
    if (!e.defined || !e.sides_ok || !(x[0] >= -sl && x[1] >= -sl && x[0] + x[1] <= 1.0 + sl) ||
        !(e.u2 >= -sl && e.v2 >= -sl && e.u2 + e.v2 <= 1.0 + sl))
        return std::nullopt;
    if (!(glm::length(e.x3 - target) <= o.trace_tolerance * (e.tau1 + e.tau2)))
        return std::nullopt;
    TwoVertexPath path;
    path.u1 = x[0];
    path.v1 = x[1];
    path.u2 = e.u2;
    path.v2 = e.v2;
    path.x1 = e.x1;
    path.x2 = e.x2;
    path.x3 = e.x3;
    path.d0 = e.d0;
    path.d1 = e.d1;
    path.d2 = e.d2;
    path.n1 = e.n1;
    path.n2 = e.n2;
    path.entering1 = e.entering1;
    path.entering2 = e.entering2;
    path.eta1 = e.eta1;
    path.eta2 = e.eta2;
    path.irradiance = e.irradiance;
    return path;
}

}  // namespace

TwoVertexSolveResult solve_two_vertex_paths(const ChainVertex& first, const ChainVertex& second,
                                            const Vec3& light,
                                            const geometry::Receiver& receiver, double u3,
                                            double v3, const TwoVertexSolveOptions& options) {
    TwoVertexSolveResult result;
    const geometry::Triangle g1{first.tri.p0, first.tri.e1, first.tri.e2};
    const geometry::Triangle g2{second.tri.p0, second.tri.e1, second.tri.e2};
    if (g1.is_degenerate() || g2.is_degenerate() || receiver.is_degenerate() ||
        same_triangle(first.tri, second.tri))
        return result;
    TwoVertexSolveStats& st = result.stats;
    const Vec3 target = receiver.point(u3, v3);
    const bool fast = options.method == SolveMethod::fast;
    const TwoVertexBranches branches = two_vertex_branches(first, second);
    for (std::size_t k = 0; k < branches.count; ++k) {
        const Problem p{first,
                        second,
                        light,
                        receiver,
                        u3,
                        v3,
                        branches.items[k],
                        options.receiver_two_sided};
        ++st.branches;
        std::vector<Start> starts;
        if (fast) {
            if (!may_hold_root(p, image(p, bounds::Box{}, false))) {
                ++st.square_excluded;
                continue;
            }
            // The square's value image did not exclude it: search its quarters (its
            // derivative image is rarely tight enough to isolate or exclude anything).
            ++st.searched;
            std::vector<bounds::Box> quarters;
            for (int q = 0; q < 4; ++q)
                quarters.push_back(bounds::Box{0.5 * (q & 1), 0.5 * (q >> 1), 0.5, 0.5});
            starts = search(p, std::move(quarters), options, st);
        } else {
            ++st.searched;
            starts = search(p, {bounds::Box{}}, options, st);
        }
        for (const Start& s : starts) {
            ++st.newton_starts;
            // A leaf's Newton iteration is kept within k_leash box sides of it: a root
            // further out lies in another box of the partition, which has its own start
            // (or was proven root-free), so following it there only repeats work.
            const double m = k_leash * s.box.du;
            const bounds::Box leash{s.box.u0 - m, s.box.v0 - m, s.box.du + 2 * m,
                                    s.box.dv + 2 * m};
            const auto x =
                newton(p, s, options.max_newton_iterations, s.leaf ? &leash : nullptr);
            if (!x)
                continue;
            auto path = accept(p, *x, target, options);
            if (!path) {
                ++st.rejected;
                continue;
            }
            path->isolated = s.isolated;
            const bool dup = std::any_of(
                result.paths.begin(), result.paths.end(), [&](const TwoVertexPath& q) {
                    return std::max(std::fabs(q.u1 - path->u1), std::fabs(q.v1 - path->v1)) <=
                           options.dedup_distance;
                });
            if (!dup)
                result.paths.push_back(*path);
        }
    }
    return result;
}

}  // namespace caustics::solve
