// SPDX-License-Identifier: Apache-2.0
// All one-bounce specular paths of a triangle. Per half-vector sub-problem the fast
// method tries two cheap proofs before the rigorous interval search (interval_search.h):
// direction-cone exclusion of the whole triangle (cone_exclusion.h), then a Newton root
// from the centroid certified as the only root of the unit square. Every candidate root
// is accepted by the forward-trace validation alone (path_geometry.cpp).
#include "common/solve/specular_solve.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>

#include "common/geometry/triangle.h"
#include "common/solve/cone_exclusion.h"
#include "common/solve/interval_search.h"
#include "common/solve/solve_math.h"

namespace caustics::solve {
namespace {

using detail::Dual;
using detail::Eval;
using detail::Interval;
using detail::Problem;
using detail::SideRule;
using detail::Start;

// A box [u0, u1] x [v0, v1] of barycentric coordinates.
struct UvBox {
    double u0 = 0.0, u1 = 1.0, v0 = 0.0, v1 = 1.0;
};

// True when the interval Jacobian of F over the box is regular: 0 is outside the
// enclosure of det J = J00 J11 - J01 J10 (each entry once, so it holds det M for every
// real M in J(X)). Then F is injective on the (convex) box: F(x) - F(y) = M (x - y)
// with row k of M the gradient of F_k at a point of [x, y] (mean value theorem), M in
// J(X), det M != 0, so F(x) = F(y) forces x = y.
bool jacobian_regular_on(const Problem& p, const UvBox& b) {
    using DI = Dual<Interval>;
    const Eval<DI> e =
        detail::evaluate(p, DI{Interval(b.u0, b.u1), Interval(1.0), Interval(0.0)},
                         DI{Interval(b.v0, b.v1), Interval(0.0), Interval(1.0)});
    const Interval det = e.r0.du * e.r1.dv - e.r0.dv * e.r1.du;
    return !det.is_empty() && std::isfinite(det.lower()) && std::isfinite(det.upper()) &&
           !det.contains(0.0);
}

// Largest side of the box on which the fast method certifies a Newton root; past it the
// interval Jacobian is rarely regular and the interval search is the cheaper proof.
constexpr double k_max_certified_side = 2.0;
// Newton iterations of the fast method's attempt: from the centroid of a small curved
// triangle it converges in 4 to 6 when a root is near; a slow one is left to the search.
constexpr int k_fast_newton_iterations = 8;

struct Certificate {
    std::optional<Start> root;     // the only root of the certified box
    bool square_singular = false;  // J([0, 1]^2) is not regular (Newton root inside it)
};

// The fast method's second proof: Newton from the centroid converges to a root x*, and
// F is injective on the box B = hull([0, 1]^2, x*), so x* is B's only root. The caller
// polishes and validates it: inside the triangle it is the only path, outside (x* in
// B minus the triangle) the triangle has none. No root: not proven, search.
Certificate certify_unique_root(const Problem& p, const SolveOptions& o) {
    Start centroid;
    centroid.u = centroid.v = 1.0 / 3.0;
    const auto x = detail::newton(p, centroid, std::min(o.max_newton_iterations,
                                                        k_fast_newton_iterations));
    if (!x || !std::isfinite((*x)[0]) || !std::isfinite((*x)[1]))
        return {};  // (min / max below would silently drop a NaN)
    const UvBox b{std::min(0.0, (*x)[0]), std::max(1.0, (*x)[0]), std::min(0.0, (*x)[1]),
                  std::max(1.0, (*x)[1])};
    if (!(b.u1 - b.u0 <= k_max_certified_side && b.v1 - b.v0 <= k_max_certified_side))
        return {};
    if (!jacobian_regular_on(p, b))
        return {std::nullopt, b.u1 - b.u0 == 1.0 && b.v1 - b.v0 == 1.0};
    Start s;
    s.u = (*x)[0];
    s.v = (*x)[1];
    return {s, false};
}

}  // namespace

SolveResult solve_paths_with_stats(const bounds::SpecularTriangle& tri, const Vec3& light,
                                   const Vec3& x2, Event event, double ior,
                                   const SolveOptions& options) {
    SolveResult result;
    const geometry::Triangle geo{tri.p0, tri.e1, tri.e2};
    if (geo.is_degenerate())
        return result;
    Problem base;
    base.tri = tri;
    base.light = light;
    base.x2 = x2;
    base.g = glm::cross(tri.e1, tri.e2);
    base.t1 = glm::normalize(tri.e1);
    base.t2 = glm::normalize(glm::cross(base.g, base.t1));
    // Sub-problems: h = ci w_i + co w_o and the side signs of their admissible points.
    // At most two (T: entering and exiting); a fixed array, no allocation per solve.
    std::array<std::pair<Problem, SideRule>, 2> problems;
    std::size_t problem_count = 0;
    if (event == Event::reflection) {
        const Vec3 to_light = light - tri.p0;
        const double gl = glm::dot(base.g, to_light);
        SideRule rule{1, 1, 0};
        // g . (pL - x1) is constant on the plane; use its sign unless nearly 0.
        if (std::fabs(gl) > 1e-9 * glm::length(base.g) * glm::length(to_light))
            rule.g_side = gl > 0.0 ? 1 : -1;
        problems[problem_count++] = {base, rule};
    } else {
        Problem enter = base, exit = base;
        enter.ci = 1.0 / ior;  // eta_i / eta_o, light outside
        exit.ci = ior;
        problems[problem_count++] = {enter, SideRule{1, -1, 0}};
        problems[problem_count++] = {exit, SideRule{-1, 1, 0}};
    }
    SolveStats& st = result.stats;
    const bool fast = options.method == SolveMethod::fast;
    for (std::size_t k = 0; k < problem_count; ++k) {
        const auto& [p, rule] = problems[k];
        std::vector<Start> starts;
        if (fast && detail::cone_excludes(p, rule)) {
            ++st.cone_excluded;
            continue;
        }
        const Certificate c = fast ? certify_unique_root(p, options) : Certificate{};
        if (c.root) {
            ++st.certified;
            starts.push_back(*c.root);
        } else {
            // A singular J(X) on the square: its Krawczyk test would fail, so the search
            // starts from the quarters.
            st.searched += fast ? 1 : 0;
            starts = detail::interval_search(p, rule, options, st, c.square_singular);
        }
        for (const Start& s : starts) {
            ++st.newton_starts;
            const auto x = detail::newton(p, s, options.max_newton_iterations);
            if (!x)
                continue;
            auto path = detail::validate_path(tri, light, x2, event, ior, (*x)[0],
                                              (*x)[1], options);
            if (!path) {
                ++st.rejected;
                continue;
            }
            path->isolated = s.isolated;
            const bool dup = std::any_of(
                result.paths.begin(), result.paths.end(), [&](const SpecularPath& q) {
                    return std::max(std::fabs(q.u - path->u), std::fabs(q.v - path->v)) <=
                           options.dedup_distance;
                });
            if (!dup)
                result.paths.push_back(*path);
        }
    }
    return result;
}

std::vector<SpecularPath> solve_paths(const bounds::SpecularTriangle& tri,
                                      const Vec3& light, const Vec3& x2, Event event,
                                      double ior, const SolveOptions& options) {
    return solve_paths_with_stats(tri, light, x2, event, ior, options).paths;
}

}  // namespace caustics::solve
