// SPDX-License-Identifier: Apache-2.0
// Oracle path sampler and all-solutions search: determinism, cells, folds, two solutions.
#include "tests/support/path_sampler.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <glm/geometric.hpp>

#include "tests/support/procedural_meshes.h"

namespace caustics::testing {
namespace {

geometry::Receiver horizontal_receiver(Real height, Real half) {
    return geometry::Receiver{Vec3(-half, height, -half), Vec3(2 * half, 0, 0),
                              Vec3(0, 0, 2 * half)};
}

OracleSetup reflection_setup(const Vec3& light, const geometry::Receiver& rec, int res) {
    OracleSetup s;
    s.light = light;
    s.receiver = rec;
    s.res = res;
    s.event = SpecularEvent::reflection;
    return s;
}

TEST(PathSampler, DeterministicForASeed) {
    const auto refs = triangle_refs(wavy_sheet(6, 0.1), 3);
    const OracleSetup setup =
        reflection_setup(Vec3(0.2, 3, -0.1), horizontal_receiver(2.0, 2.0), 32);
    const auto a = sample_paths(refs, setup, 500, 42);
    const auto b = sample_paths(refs, setup, 500, 42);
    const auto c = sample_paths(refs, setup, 500, 43);
    ASSERT_EQ(a.size(), b.size());
    ASSERT_GT(a.size(), 100u);
    for (std::size_t k = 0; k < a.size(); ++k) {
        EXPECT_EQ(a[k].triangle, b[k].triangle);
        EXPECT_EQ(a[k].u, b[k].u);
        EXPECT_EQ(a[k].v, b[k].v);
        EXPECT_EQ(a[k].irradiance.value, b[k].irradiance.value);
    }
    bool differs = c.size() != a.size();
    for (std::size_t k = 0; !differs && k < a.size(); ++k)
        differs = a[k].u != c[k].u;
    EXPECT_TRUE(differs);
}

TEST(PathSampler, SamplesAreConsistentWithTheForwardMap) {
    const geometry::Mesh sheet = wavy_sheet(5, 0.12, 1.0, Vec3(0.0), 1.5);
    const auto refs = triangle_refs(sheet, 2);
    const int res = 17;
    const OracleSetup setup =
        reflection_setup(Vec3(0.2, 3, -0.1), horizontal_receiver(1.5, 1.2), res);
    SampleStats stats;
    const auto samples = sample_paths(refs, setup, 3000, 5, {}, &stats);
    EXPECT_EQ(stats.drawn, 3000u);
    EXPECT_EQ(stats.admissible, samples.size());
    EXPECT_LT(stats.admissible, stats.drawn);  // the small receiver misses some rays
    EXPECT_GT(stats.admissible, 300u);
    std::size_t unreliable = 0;
    for (const PathSample& s : samples) {
        EXPECT_EQ(s.object, 2);
        ASSERT_GE(s.triangle, 0);
        ASSERT_LT(s.triangle, static_cast<int>(sheet.triangle_count()));
        EXPECT_TRUE(s.u >= 0 && s.v >= 0 && s.u + s.v <= 1);
        const auto hit =
            trace_one_bounce(specular_triangle(sheet, s.triangle), s.u, s.v, setup);
        ASSERT_TRUE(hit.has_value());
        EXPECT_EQ(hit->u2, s.u2);
        EXPECT_EQ(hit->v2, s.v2);
        EXPECT_EQ(s.cell.i, std::min(res - 1, static_cast<int>(std::floor(s.u2 * res))));
        EXPECT_EQ(s.cell.j, std::min(res - 1, static_cast<int>(std::floor(s.v2 * res))));
        EXPECT_GT(s.irradiance.value, 0.0);
        unreliable += s.irradiance.reliable ? 0 : 1;
    }
    EXPECT_EQ(unreliable, stats.unreliable);
    RecordProperty("unreliable", static_cast<int>(unreliable));
}

// Triangles are drawn uniformly and barycentrics uniformly on each triangle.
TEST(PathSampler, DrawsUniformlyOverTrianglesAndBarycentrics) {
    const auto refs = triangle_refs(square_mirror(Vec3(0.0), 1.0), 0);
    ASSERT_EQ(refs.size(), 2u);
    const OracleSetup setup =
        reflection_setup(Vec3(0.0, 1e3, 0.0), horizontal_receiver(10.0, 1e3), 4);
    const std::size_t n = 40000;
    const auto samples = sample_paths(refs, setup, n, 11);
    ASSERT_EQ(samples.size(), n);  // everything lands on the huge receiver
    Real first = 0, mean_u = 0, mean_v = 0, below_diag = 0;
    for (const PathSample& s : samples) {
        first += s.triangle == 0 ? 1 : 0;
        mean_u += s.u;
        mean_v += s.v;
        below_diag += s.u + s.v < 0.5 ? 1 : 0;  // area fraction 1/4
    }
    const Real m = static_cast<Real>(n);
    EXPECT_NEAR(first / m, 0.5, 0.01);
    EXPECT_NEAR(mean_u / m, 1.0 / 3, 0.005);
    EXPECT_NEAR(mean_v / m, 1.0 / 3, 0.005);
    EXPECT_NEAR(below_diag / m, 0.25, 0.01);
}

TEST(PathSampler, SkipsDegenerateTrianglesKeepingIds) {
    geometry::Mesh mesh = mesh_from_triangles(
        {specular_triangle(square_mirror(Vec3(0.0), 1.0), 0),
         specular_triangle(zero_area_triangle(), 0),
         specular_triangle(sliver_triangle(Vec3(-1, 0, 0), Vec3(1, 0, 0), 1e-6), 0)});
    const auto refs = triangle_refs(mesh, 0);
    ASSERT_EQ(refs.size(), 2u);
    EXPECT_EQ(refs[0].triangle, 0);
    EXPECT_EQ(refs[1].triangle, 2);
    const OracleSetup setup =
        reflection_setup(Vec3(0.1, 3, 0.1), horizontal_receiver(2.0, 50.0), 8);
    for (const PathSample& s : sample_paths(refs, setup, 2000, 3)) {
        EXPECT_NE(s.triangle, 1);
        EXPECT_TRUE(s.irradiance.reliable);
    }
}

// A plane mirror maps injectively: exactly one solution, with the mirror-image
// irradiance.
TEST(SumOfPaths, FlatMirrorHasOneSolution) {
    const geometry::Mesh mirror = square_mirror(Vec3(0.0, 0.1, 0.0), 1.0, 15.0);
    const SpecularTriangle tri = specular_triangle(mirror, 1);
    const Vec3 light(0.2, 3.0, 0.4);
    const OracleSetup setup = reflection_setup(light, horizontal_receiver(2.0, 4.0), 8);
    const auto hit = trace_one_bounce(tri, 0.25, 0.4, setup);
    ASSERT_TRUE(hit.has_value());
    const PathSum sum = sum_of_paths(tri, setup, Vec2(hit->u2, hit->v2));
    ASSERT_EQ(sum.solutions.size(), 1u);
    EXPECT_NEAR(sum.solutions[0].u, 0.25, 1e-9);
    EXPECT_NEAR(sum.solutions[0].v, 0.4, 1e-9);
    const Vec3 n = mirror.normal(1, 0);
    const Vec3 image = light - 2.0 * glm::dot(light - mirror.position(1, 0), n) * n;
    const Vec3 d = hit->x2 - image;
    const Real expected = std::fabs(d.y) / std::pow(glm::length(d), 3.0);
    EXPECT_NEAR(sum.irradiance / expected, 1.0, 1e-7);
    EXPECT_TRUE(sum.reliable);
}

// The folding mirror of procedural_meshes.h on the line z = 0 (u = (1 - v) / 2).
struct FoldCase {
    geometry::Mesh mesh = folding_mirror(2.0);
    SpecularTriangle tri = specular_triangle(mesh, 0);
    OracleSetup setup =
        reflection_setup(Vec3(0, 20, 0), horizontal_receiver(0.3, 1.5), 32);

    static Vec2 on_line(Real v) { return Vec2(0.5 * (1.0 - v), v); }
    Real u2_on_line(Real v) const {
        const Vec2 b = on_line(v);
        return extend_one_bounce(tri, b.x, b.y, setup)->u2;
    }
    // det d(u2, v2) / d(u, v) by central differences.
    Real det(Real v) const {
        const Vec2 b = on_line(v);
        const Real h = 1e-6;
        auto at = [&](Real du, Real dv) {
            const auto hit = extend_one_bounce(tri, b.x + du, b.y + dv, setup);
            return Vec2(hit->u2, hit->v2);
        };
        const Vec2 ju = (at(h, 0) - at(-h, 0)) / (2 * h);
        const Vec2 jv = (at(0, h) - at(0, -h)) / (2 * h);
        return ju.x * jv.y - jv.x * ju.y;
    }
    // v of the maximum of u2 along the line over admissible hits (the fold is there:
    // about v = 0.35; beyond v ~ 0.67 the rays miss or point away from the receiver).
    Real v_peak() const {
        Real best_v = 0, best = -1e9;
        for (int k = 0; k <= 2000; ++k) {
            const Real v = k / 2000.0;
            const Vec2 b = on_line(v);
            if (!trace_one_bounce(tri, b.x, b.y, setup))
                continue;
            if (u2_on_line(v) > best) {
                best = u2_on_line(v);
                best_v = v;
            }
        }
        return best_v;
    }
};

TEST(SumOfPaths, FoldingMirrorHasTwoSolutions) {
    const FoldCase fold;
    const Real peak = fold.v_peak();
    ASSERT_GT(peak, 0.1);
    ASSERT_LT(peak, 0.6);  // the fold is inside the triangle
    const Vec2 a = FoldCase::on_line(0.6 * peak);
    const auto hit = trace_one_bounce(fold.tri, a.x, a.y, fold.setup);
    ASSERT_TRUE(hit.has_value());
    const PathSum sum = sum_of_paths(fold.tri, fold.setup, Vec2(hit->u2, hit->v2));
    ASSERT_EQ(sum.solutions.size(), 2u);
    EXPECT_TRUE(sum.reliable);
    const PathSolution& first =
        sum.solutions[0];  // sorted by u: the far side has small u
    const PathSolution& second = sum.solutions[1];
    EXPECT_NEAR(second.u, a.x, 1e-8);
    EXPECT_NEAR(second.v, a.y, 1e-8);
    EXPECT_GT(first.v, peak);  // beyond the fold
    for (const PathSolution& s : sum.solutions) {
        EXPECT_NEAR(s.hit.u2, hit->u2, 1e-10);
        EXPECT_NEAR(s.hit.v2, hit->v2, 1e-10);
        EXPECT_GT(s.irradiance.value, 0.0);
    }
    EXPECT_NEAR(sum.irradiance, first.irradiance.value + second.irradiance.value, 1e-12);
    EXPECT_NE(std::signbit(fold.det(first.v)), std::signbit(fold.det(second.v)));
}

// Sampled paths near both solutions: sum_of_paths at their receiver point recovers the
// sample among two solutions, with the sample's irradiance.
TEST(SumOfPaths, AgreesWithSamplerOnBothSheets) {
    const FoldCase fold;
    const Real peak = fold.v_peak();
    const Vec2 a = FoldCase::on_line(0.6 * peak);
    const auto hit = trace_one_bounce(fold.tri, a.x, a.y, fold.setup);
    ASSERT_TRUE(hit.has_value());
    const PathSum sum = sum_of_paths(fold.tri, fold.setup, Vec2(hit->u2, hit->v2));
    ASSERT_EQ(sum.solutions.size(), 2u);
    const auto samples =
        sample_paths({TriangleRef{0, 0, fold.tri}}, fold.setup, 20000, 9);
    int checked = 0;
    for (const PathSolution& sol : sum.solutions) {
        // The three samples nearest to this solution.
        std::vector<const PathSample*> near;
        for (const PathSample& s : samples)
            near.push_back(&s);
        auto dist = [&](const PathSample* s) {
            return glm::length(Vec2(s->u - sol.u, s->v - sol.v));
        };
        std::partial_sort(near.begin(), near.begin() + 3, near.end(),
                          [&](auto* x, auto* y) { return dist(x) < dist(y); });
        for (int k = 0; k < 3; ++k) {
            const PathSample& s = *near[static_cast<std::size_t>(k)];
            ASSERT_LT(dist(&s), 0.05);
            const PathSum at = sum_of_paths(fold.tri, fold.setup, Vec2(s.u2, s.v2));
            EXPECT_EQ(at.solutions.size(), 2u);
            bool found = false;
            for (const PathSolution& p : at.solutions) {
                if (glm::length(Vec2(p.u - s.u, p.v - s.v)) < 1e-7) {
                    found = true;
                    EXPECT_NEAR(p.irradiance.value / s.irradiance.value, 1.0, 1e-6);
                }
            }
            EXPECT_TRUE(found) << "sample u " << s.u << " v " << s.v;
            ++checked;
        }
    }
    EXPECT_EQ(checked, 6);
}

// At the fold itself (det J = 0, found by bisection) the FD irradiance blows up and is
// flagged unreliable; a little away from it, it is reliable and much smaller.
TEST(IrradianceFd, UnreliableAtAFold) {
    const FoldCase fold;
    const Real peak = fold.v_peak();
    Real lo = 0.6 * peak, hi = 1.3 * peak;
    ASSERT_NE(std::signbit(fold.det(lo)), std::signbit(fold.det(hi)));
    for (int it = 0; it < 60; ++it) {
        const Real mid = 0.5 * (lo + hi);
        (std::signbit(fold.det(mid)) == std::signbit(fold.det(lo)) ? lo : hi) = mid;
    }
    const Vec2 at = FoldCase::on_line(lo);
    const IrradianceEstimate e = irradiance_fd(fold.tri, at.x, at.y, fold.setup);
    EXPECT_FALSE(e.reliable);
    const Vec2 away = FoldCase::on_line(lo - 0.02);
    const IrradianceEstimate f = irradiance_fd(fold.tri, away.x, away.y, fold.setup);
    EXPECT_TRUE(f.reliable);
    EXPECT_LT(f.discrepancy, 1e-4);
    EXPECT_GT(e.value, 100.0 * f.value);
}

}  // namespace
}  // namespace caustics::testing
