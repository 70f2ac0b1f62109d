// SPDX-License-Identifier: Apache-2.0
#include "tests/support/solver_comparison.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include <glm/geometric.hpp>

#include "common/bounds/chain_polynomials.h"
#include "common/solve/solve_math.h"

namespace caustics::testing {
namespace {

double rel_difference(double a, double b) {
    if (a == b)
        return 0.0;  // equal, including both +inf
    if (!std::isfinite(a) || !std::isfinite(b))
        return std::numeric_limits<double>::infinity();
    return std::fabs(a - b) / std::max(std::fabs(a), std::fabs(b));
}

std::string describe(const solve::SolveRecord& r, const solve::SolveResult& fast,
                     const solve::SolveResult& rigorous) {
    std::ostringstream s;
    s.precision(17);
    s << (r.event == solve::Event::reflection ? "R" : "T") << " x2 (" << r.x2.x << ", "
      << r.x2.y << ", " << r.x2.z << ") light (" << r.light.x << ", " << r.light.y << ", "
      << r.light.z << ") p0 (" << r.tri.p0.x << ", " << r.tri.p0.y << ", " << r.tri.p0.z
      << "): fast " << fast.paths.size() << " paths, rigorous " << rigorous.paths.size();
    for (const auto* set : {&fast, &rigorous})
        for (const solve::SpecularPath& p : set->paths)
            s << (set == &fast ? " [fast " : " [rigorous ") << p.u << ", " << p.v << ", E "
              << p.irradiance << "]";
    return s.str();
}

}  // namespace

void compare_solve(const solve::SolveRecord& r, const ComparisonTolerance& tol,
                   ComparisonReport& report) {
    solve::SolveOptions opt;
    opt.receiver_normal = r.receiver_normal;
    opt.method = solve::SolveMethod::fast;
    const solve::SolveResult fast =
        solve::solve_paths_with_stats(r.tri, r.light, r.x2, r.event, r.ior, opt);
    opt.method = solve::SolveMethod::rigorous;
    const solve::SolveResult rigorous =
        solve::solve_paths_with_stats(r.tri, r.light, r.x2, r.event, r.ior, opt);
    ++report.solves;
    report.paths_fast += fast.paths.size();
    report.paths_rigorous += rigorous.paths.size();
    report.cone_excluded += fast.stats.cone_excluded;
    report.certified += fast.stats.certified;
    report.searched += fast.stats.searched;
    if (fast.stats.work_exceeded || rigorous.stats.work_exceeded)
        ++report.work_exceeded;
    bool same = fast.paths.size() == rigorous.paths.size();
    // Match each rigorous path to the nearest fast one (paths are few per solve).
    for (const solve::SpecularPath& q : rigorous.paths) {
        double best = std::numeric_limits<double>::infinity();
        const solve::SpecularPath* match = nullptr;
        for (const solve::SpecularPath& p : fast.paths) {
            const double d = std::max(std::fabs(p.u - q.u), std::fabs(p.v - q.v));
            if (d < best) {
                best = d;
                match = &p;
            }
        }
        if (!match) {
            same = false;
            continue;
        }
        const double e = rel_difference(match->irradiance, q.irradiance);
        report.max_uv_difference = std::max(report.max_uv_difference, best);
        report.max_irradiance_rel_difference =
            std::max(report.max_irradiance_rel_difference, e);
        same = same && best <= tol.uv_tolerance && e <= tol.irradiance_rel_tolerance;
    }
    if (!same) {
        ++report.mismatched_solves;
        if (report.first_mismatches.size() < 5)
            report.first_mismatches.push_back(describe(r, fast, rigorous));
    }
}

ComparisonReport compare_on_random_lookups(const geometry::Mesh& mesh, std::size_t lookups,
                                           std::uint64_t seed,
                                           const ComparisonTolerance& tolerance) {
    ComparisonReport report;
    const geometry::Aabb box = geometry::bounds(mesh);
    const Vec3 centre = 0.5 * (box.lower + box.upper);
    const double size = std::max(glm::length(box.upper - box.lower), 1e-12);
    const std::size_t count = mesh.triangle_count();
    if (count == 0)
        return report;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    auto sphere = [&] {  // uniform direction
        const double z = 2.0 * uni(rng) - 1.0, a = 6.283185307179586 * uni(rng);
        const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
        return Vec3(s * std::cos(a), z, s * std::sin(a));
    };
    constexpr double k_offsets[3] = {0.0, 1e-3, 1e-2};
    for (std::size_t draws = 0; report.lookups < lookups && draws < 20 * lookups + 100;
         ++draws) {
        const auto k = std::min(
            count - 1, static_cast<std::size_t>(uni(rng) * static_cast<double>(count)));
        if (mesh.is_degenerate(k))
            continue;
        const bounds::SpecularTriangle tri = bounds::specular_triangle_of(mesh, k);
        Vec3 up = sphere();
        up.y = std::fabs(up.y) + 0.3;  // lights above, from all sides
        const Vec3 light = centre + (0.6 + 1.5 * uni(rng)) * size * glm::normalize(up);
        double u = uni(rng), v = uni(rng);
        if (u + v > 1.0) {
            u = 1.0 - u;
            v = 1.0 - v;
        }
        const bool reflect = report.lookups % 2 == 0;
        const solve::Event event =
            reflect ? solve::Event::reflection : solve::Event::refraction;
        const double ior = reflect ? 1.0 : 1.33;
        const Vec3 n = tri.n0 + u * tri.dn1 + v * tri.dn2;
        const solve::detail::Forward<double> f =
            solve::detail::trace(tri, light, u, v, event, ior, tri.p0 + n, n);
        const Vec3 out(f.outgoing.x, f.outgoing.y, f.outgoing.z);
        if (!(glm::length(out) > 0.5))
            continue;  // TIR or zero normal: no traced ray
        const Vec3 x1(f.x1.x, f.x1.y, f.x1.z);
        const double offset = k_offsets[report.lookups % 3] * size;
        const Vec3 x2 = x1 + (0.05 + 1.5 * uni(rng)) * size * out + offset * sphere();
        // The receiver plane: perpendicular to the ray (zero normal) or a random one.
        const Vec3 receiver_normal = uni(rng) < 0.5 ? Vec3(0.0) : sphere();
        ++report.lookups;
        std::vector<std::size_t> tuples;
        for (int d = -2; d <= 2; ++d) {
            const auto t = static_cast<long long>(k) + d;
            if (t >= 0 && t < static_cast<long long>(count))
                tuples.push_back(static_cast<std::size_t>(t));
        }
        tuples.push_back(std::min(
            count - 1, static_cast<std::size_t>(uni(rng) * static_cast<double>(count))));
        for (const std::size_t t : tuples) {
            if (mesh.is_degenerate(t))
                continue;
            const solve::SolveRecord r{
                bounds::specular_triangle_of(mesh, t), light, x2, receiver_normal, event, ior};
            compare_solve(r, tolerance, report);
        }
    }
    return report;
}

}  // namespace caustics::testing
