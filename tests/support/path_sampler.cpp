// SPDX-License-Identifier: Apache-2.0
// Brute-force oracle: seeded path sampler and Newton search for all paths to a point.
#include "tests/support/path_sampler.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <glm/geometric.hpp>

namespace caustics::testing {

std::vector<TriangleRef> triangle_refs(const geometry::Mesh& mesh, int object) {
    std::vector<TriangleRef> refs;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        if (t < mesh.degenerate.size() && mesh.is_degenerate(t))
            continue;
        refs.push_back(
            TriangleRef{object, static_cast<int>(t), specular_triangle(mesh, t)});
    }
    return refs;
}

namespace {

// Uniform in [0, 1) from the top 53 bits (std distributions are implementation-defined).
Real uniform01(std::mt19937_64& rng) {
    return static_cast<Real>(rng() >> 11) * 0x1.0p-53;
}

}  // namespace

std::vector<PathSample> sample_paths(const std::vector<TriangleRef>& triangles,
                                     const OracleSetup& setup, std::size_t n,
                                     std::uint64_t seed, const FdOptions& fd,
                                     SampleStats* stats) {
    std::vector<PathSample> samples;
    SampleStats local;
    std::mt19937_64 rng(seed);
    for (std::size_t k = 0; k < n && !triangles.empty(); ++k) {
        ++local.drawn;
        const TriangleRef& ref = triangles[rng() % triangles.size()];
        // Uniform on the triangle: fold the unit square across u + v = 1.
        Real u = uniform01(rng), v = uniform01(rng);
        if (u + v > 1.0) {
            u = 1.0 - u;
            v = 1.0 - v;
        }
        const std::optional<ForwardHit> hit = trace_one_bounce(ref.tri, u, v, setup);
        if (!hit)
            continue;
        PathSample s;
        s.object = ref.object;
        s.triangle = ref.triangle;
        s.u = u;
        s.v = v;
        s.u2 = hit->u2;
        s.v2 = hit->v2;
        s.cell = geometry::cell_of(Vec2(hit->u2, hit->v2), setup.res);
        s.irradiance = irradiance_fd(ref.tri, u, v, setup, fd);
        s.hit = *hit;
        ++local.admissible;
        if (!s.irradiance.reliable)
            ++local.unreliable;
        samples.push_back(s);
    }
    local.drawn = n;
    if (stats)
        *stats = local;
    return samples;
}

namespace {

// Residual (u2, v2)(p) - target on the extended map.
std::optional<Vec2> residual(const SpecularTriangle& tri, const OracleSetup& setup,
                             const Vec2& target, const Vec2& p) {
    const std::optional<ForwardHit> hit = extend_one_bounce(tri, p.x, p.y, setup);
    if (!hit)
        return std::nullopt;
    return Vec2(hit->u2 - target.x, hit->v2 - target.y);
}

Real max_abs(const Vec2& a) { return std::max(std::fabs(a.x), std::fabs(a.y)); }

}  // namespace

std::optional<Vec2> solve_path(const SpecularTriangle& tri, const OracleSetup& setup,
                               const Vec2& target, const Vec2& seed,
                               const SolveOptions& options) {
    Vec2 x = seed;
    std::optional<Vec2> f = residual(tri, setup, target, x);
    if (!f)
        return std::nullopt;
    const Real h = options.jacobian_step;
    for (int it = 0; it < options.max_iterations; ++it) {
        if (max_abs(*f) < options.tolerance)
            return x;
        const auto fup = residual(tri, setup, target, x + Vec2(h, 0.0));
        const auto fum = residual(tri, setup, target, x - Vec2(h, 0.0));
        const auto fvp = residual(tri, setup, target, x + Vec2(0.0, h));
        const auto fvm = residual(tri, setup, target, x - Vec2(0.0, h));
        if (!fup || !fum || !fvp || !fvm)
            return std::nullopt;
        const Vec2 ju = (*fup - *fum) / (2.0 * h);  // column d(u2, v2)/du
        const Vec2 jv = (*fvp - *fvm) / (2.0 * h);
        const Real det = ju.x * jv.y - jv.x * ju.y;
        if (!(std::fabs(det) > 0.0) || !std::isfinite(det))
            return std::nullopt;
        // Newton step -J^-1 f (Cramer), limited to 0.25 barycentric units.
        Vec2 step(-(f->x * jv.y - jv.x * f->y) / det, -(ju.x * f->y - f->x * ju.y) / det);
        const Real len = glm::length(step);
        if (len > 0.25)
            step *= 0.25 / len;
        // Backtracking on |f|.
        bool accepted = false;
        Real lambda = 1.0;
        for (int k = 0; k < 30; ++k, lambda *= 0.5) {
            const Vec2 xn = x + lambda * step;
            const std::optional<Vec2> fn = residual(tri, setup, target, xn);
            if (fn && glm::length(*fn) < glm::length(*f)) {
                x = xn;
                f = fn;
                accepted = true;
                break;
            }
        }
        if (!accepted || std::fabs(x.x) > 4.0 || std::fabs(x.y) > 4.0)
            return max_abs(*f) < options.tolerance ? std::optional<Vec2>(x)
                                                   : std::nullopt;
    }
    return max_abs(*f) < options.tolerance ? std::optional<Vec2>(x) : std::nullopt;
}

PathSum sum_of_paths(const SpecularTriangle& tri, const OracleSetup& setup,
                     const Vec2& target, const SolveOptions& options,
                     const FdOptions& fd) {
    PathSum sum;
    const int g = std::max(options.grid, 1);
    for (int i = 0; i < g; ++i) {
        for (int j = 0; j < g; ++j) {
            const Vec2 seed((i + 0.5) / g, (j + 0.5) / g);
            if (seed.x + seed.y > 1.0)
                continue;
            const std::optional<Vec2> found =
                solve_path(tri, setup, target, seed, options);
            if (!found)
                continue;
            Real u = found->x, v = found->y;
            const Real slack = options.inside_slack;
            if (u < -slack || v < -slack || u + v > 1.0 + slack)
                continue;
            u = std::max(u, 0.0);
            v = std::max(v, 0.0);
            if (u + v > 1.0) {
                const Real s = 1.0 / (u + v);
                u *= s;
                v *= s;
            }
            const bool duplicate = std::any_of(
                sum.solutions.begin(), sum.solutions.end(), [&](const PathSolution& p) {
                    return glm::length(Vec2(p.u - u, p.v - v)) < options.dedup_distance;
                });
            if (duplicate)
                continue;
            const std::optional<ForwardHit> hit = trace_one_bounce(tri, u, v, setup);
            if (!hit)
                continue;
            sum.solutions.push_back(
                PathSolution{u, v, *hit, irradiance_fd(tri, u, v, setup, fd)});
        }
    }
    std::sort(sum.solutions.begin(), sum.solutions.end(),
              [](const PathSolution& a, const PathSolution& b) {
                  return a.u != b.u ? a.u < b.u : a.v < b.v;
              });
    for (const PathSolution& p : sum.solutions) {
        sum.irradiance += p.irradiance.value;
        sum.error += p.irradiance.error;
        sum.reliable = sum.reliable && p.irradiance.reliable;
    }
    return sum;
}

}  // namespace caustics::testing
