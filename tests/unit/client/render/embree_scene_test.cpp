// SPDX-License-Identifier: Apache-2.0
// Tests for EmbreeScene against a double-precision Moller-Trumbore brute force over all
// triangles: nearest object/triangle/t/barycentrics on seeded random rays (a quad and
// loaded shared meshes), t ranges, self-intersection offsets, shadow rays, concurrency.
#include "client/render/embree_scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <glm/geometric.hpp>

#include "common/scene/scene.h"
#include "tests/support/test_scene.h"

namespace caustics::render {
namespace {

constexpr const char* k_quad_scene = R"({
  "format": "caustics-scene/1",
  "lights": [{"type": "point", "position": [0, 0, 5], "intensity": [1, 1, 1]}],
  "materials": {"wall": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
  "objects": [
    {"quad": {"origin": [-1, -1, 0], "edge_u": [2, 0, 0], "edge_v": [0, 2, 0]},
     "material": "wall", "receiver": true}
  ]
})";

// A receiver quad, a glass ball80 and the plane_low mirror (both loaded from the shared
// meshes), and a second, rotated ball: curved and flat, shared and instanced meshes.
constexpr const char* k_mixed_scene = R"({
  "format": "caustics-scene/1",
  "lights": [{"type": "point", "position": [0.3, -0.5, 4.5], "intensity": [10, 10, 10]}],
  "materials": {
    "mirror": {"type": "conductor", "eta": [0.2, 0.2, 0.2], "k": [3, 3, 3]},
    "glass": {"type": "dielectric", "ior": 1.5},
    "wall": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"quad": {"origin": [-3, -3, -1], "edge_u": [6, 0, 0], "edge_v": [0, 6, 0]},
     "material": "wall", "receiver": true},
    {"mesh": "ball80.obj", "material": "glass",
     "transform": {"scale": 0.6, "translate": [0.3, -0.5, 1.2]}},
    {"mesh": "plane_low.obj", "material": "mirror",
     "transform": {"scale": 0.5, "translate": [0, 0, 2.5]}},
    {"mesh": "ball80.obj", "material": "glass",
     "transform": {"scale": [0.4, 0.7, 0.5], "rotate_deg": {"axis": [1, 1, 0],
                   "angle": 33}, "translate": [-1.4, 1.1, 0.4]}}
  ]
})";

scene::Scene load(const char* json, const char* name) {
    return caustics::testing::parse_test_scene(json, name);
}

struct BruteHit {
    std::size_t object = 0;
    std::size_t triangle = 0;
    double t = 0.0, u = 0.0, v = 0.0;
};

// Nearest hit in double precision over every non-degenerate triangle; `slack` widens
// (> 0) or shrinks (< 0) the triangles in barycentric units.
std::optional<BruteHit> brute_force(const scene::Scene& sc, const Vec3& o, const Vec3& d,
                                    double t_min, double t_max, double slack) {
    std::optional<BruteHit> best;
    for (std::size_t obj = 0; obj < sc.objects.size(); ++obj) {
        const geometry::Mesh& m = sc.mesh_of(obj);
        for (std::size_t tri = 0; tri < m.triangle_count(); ++tri) {
            if (m.is_degenerate(tri))
                continue;
            const Vec3 p0 = m.position(tri, 0);
            const Vec3 e1 = m.position(tri, 1) - p0;
            const Vec3 e2 = m.position(tri, 2) - p0;
            const Vec3 pv = glm::cross(d, e2);
            const double det = glm::dot(e1, pv);
            if (det == 0.0)
                continue;
            const double inv = 1.0 / det;
            const Vec3 s = o - p0;
            const double u = glm::dot(s, pv) * inv;
            const Vec3 q = glm::cross(s, e1);
            const double v = glm::dot(d, q) * inv;
            const double t = glm::dot(e2, q) * inv;
            if (u < -slack || v < -slack || u + v > 1.0 + slack)
                continue;
            if (t < t_min || t > t_max)
                continue;
            if (!best || t < best->t)
                best = BruteHit{obj, tri, t, u, v};
        }
    }
    return best;
}

bool same_triangle(const std::optional<BruteHit>& a, const std::optional<BruteHit>& b) {
    if (!a || !b)
        return !a && !b;
    return a->object == b->object && a->triangle == b->triangle;
}

// A random ray aimed at (near) a random triangle of a random object, from a random
// origin in a sphere of radius 8, so most rays hit and many cross several objects.
void random_ray(const scene::Scene& sc, std::mt19937_64& rng, Vec3& o, Vec3& d) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::normal_distribution<double> gauss(0.0, 1.0);
    const auto pick = [&](std::size_t count) {
        return std::min(count - 1, static_cast<std::size_t>(
                                       unit(rng) * static_cast<double>(count)));
    };
    const std::size_t obj = pick(sc.objects.size());
    const geometry::Mesh& m = sc.mesh_of(obj);
    const std::size_t tri = pick(m.triangle_count());
    double a = unit(rng), b = unit(rng);
    if (a + b > 1.0) {
        a = 1.0 - a;
        b = 1.0 - b;
    }
    const Vec3 aim = (1.0 - a - b) * m.position(tri, 0) + a * m.position(tri, 1) +
                     b * m.position(tri, 2) +
                     0.05 * Vec3(gauss(rng), gauss(rng), gauss(rng));
    o = 8.0 * glm::normalize(Vec3(gauss(rng), gauss(rng), gauss(rng))) * unit(rng);
    // Non-unit directions: t is in units of |d|.
    d = (aim - o) * (0.5 + unit(rng));
    if (glm::length(d) < 1e-6)
        d = Vec3(0.0, 0.0, -1.0);
}

TEST(EmbreeScene, QuadHitsMatchTheAnalyticAnswer) {
    const scene::Scene sc = load(k_quad_scene, "quad.json");
    auto es = EmbreeScene::build(sc);
    ASSERT_TRUE(es.has_value()) << es.error().message;
    // Quad triangles: 0 = (o, o+u, o+u+v), 1 = (o, o+u+v, o+v), o = (-1, -1, 0).
    const struct {
        double x, y;
    } points[] = {{0.5, -0.25}, {-0.5, 0.25}, {0.9, -0.9}, {-0.9, 0.9}, {0.1, 0.05}};
    for (const auto& p : points) {
        const Vec3 o(p.x, p.y, 2.0);
        auto hit = es->intersect(o, Vec3(0.0, 0.0, -4.0), 0.0, 10.0);
        ASSERT_TRUE(hit.has_value());
        const double a = (p.x + 1.0) / 2.0, b = (p.y + 1.0) / 2.0;
        EXPECT_EQ(hit->object, 0u);
        EXPECT_EQ(hit->triangle, a >= b ? 0u : 1u);
        EXPECT_NEAR(hit->t, 0.5, 1e-15);
        const double u = a >= b ? a - b : a;
        const double v = a >= b ? b : b - a;
        EXPECT_NEAR(hit->barycentric.x, u, 1e-12);
        EXPECT_NEAR(hit->barycentric.y, v, 1e-12);
        EXPECT_NEAR(glm::length(hit->point - Vec3(p.x, p.y, 0.0)), 0.0, 1e-12);
        EXPECT_NEAR(glm::length(hit->geometric_normal - Vec3(0, 0, 1)), 0.0, 1e-15);
        EXPECT_NEAR(std::abs(hit->shading_normal.z), 1.0, 1e-12);
    }
    // Misses: outside the quad, pointing away, range before the quad, zero direction.
    EXPECT_FALSE(es->intersect(Vec3(1.5, 0, 2), Vec3(0, 0, -1), 0.0, 10.0).has_value());
    EXPECT_FALSE(es->intersect(Vec3(0, 0, 2), Vec3(0, 0, 1), 0.0, 10.0).has_value());
    EXPECT_FALSE(es->intersect(Vec3(0, 0, 2), Vec3(0, 0, -1), 0.0, 1.99).has_value());
    EXPECT_FALSE(es->intersect(Vec3(0, 0, 2), Vec3(0, 0, -1), 2.01, 10.0).has_value());
    EXPECT_FALSE(es->intersect(Vec3(0, 0, 2), Vec3(0.0), 0.0, 10.0).has_value());
    // Both faces are hit (no culling).
    EXPECT_TRUE(es->intersect(Vec3(0, 0, -2), Vec3(0, 0, 1), 0.0, 10.0).has_value());
}

// Tolerance: Embree rounds vertices, origins and directions to float (relative 2^-24);
// with |coordinates| <= 8 and triangle edges >= ~0.05 here, that moves a crossing by
// under ~1e-5 in barycentric units. A ray is "unambiguous" when the nearest triangle is
// the same with all triangles shrunk and widened by k_slack = 1e-4 (10x margin): then
// Embree must pick exactly that triangle, and after the double refinement t and the
// barycentrics must agree with the brute force to double rounding (1e-9).
constexpr double k_slack = 1e-4;

TEST(EmbreeScene, RandomRaysMatchDoubleBruteForce) {
    const scene::Scene sc = load(k_mixed_scene, "mixed.json");
    ASSERT_EQ(sc.objects.size(), 4u);
    auto es = EmbreeScene::build(sc, "threads=2");
    ASSERT_TRUE(es.has_value()) << es.error().message;
    std::mt19937_64 rng(20240611);
    const int n = 4000;
    int hits = 0, ambiguous = 0;
    std::set<std::size_t> objects_hit;
    for (int i = 0; i < n; ++i) {
        Vec3 o, d;
        random_ray(sc, rng, o, d);
        const double t_max = i % 5 == 0 ? 1.0 : 1e30;  // some finite ranges
        const auto strict = brute_force(sc, o, d, 0.0, t_max, 0.0);
        const auto wide = brute_force(sc, o, d, 0.0, t_max, k_slack);
        const auto narrow = brute_force(sc, o, d, 0.0, t_max, -k_slack);
        const auto hit = es->intersect(o, d, 0.0, t_max);
        if (!same_triangle(wide, narrow)) {
            ++ambiguous;
            if (hit && strict) {  // near an edge: either neighbour, about the same t
                EXPECT_NEAR(hit->t, strict->t, 1e-3 * (1.0 + strict->t)) << "ray " << i;
            }
            continue;
        }
        ASSERT_EQ(hit.has_value(), strict.has_value()) << "ray " << i;
        if (!hit)
            continue;
        ++hits;
        objects_hit.insert(strict->object);
        ASSERT_EQ(hit->object, strict->object) << "ray " << i;
        ASSERT_EQ(hit->triangle, strict->triangle) << "ray " << i;
        EXPECT_NEAR(hit->t, strict->t, 1e-9 * (1.0 + strict->t)) << "ray " << i;
        EXPECT_NEAR(hit->barycentric.x, strict->u, 1e-9) << "ray " << i;
        EXPECT_NEAR(hit->barycentric.y, strict->v, 1e-9) << "ray " << i;
        EXPECT_LT(glm::length(hit->point - (o + strict->t * d)),
                  1e-9 * (1.0 + glm::length(o)));
        // Normals against an independent evaluation from the mesh.
        const geometry::Mesh& m = sc.mesh_of(strict->object);
        const Vec3 ng = m.triangle(strict->triangle).unit_normal();
        EXPECT_LT(glm::length(hit->geometric_normal - ng), 1e-12);
        const Vec3 ns = glm::normalize((1 - strict->u - strict->v) *
                                           m.normal(strict->triangle, 0) +
                                       strict->u * m.normal(strict->triangle, 1) +
                                       strict->v * m.normal(strict->triangle, 2));
        EXPECT_LT(glm::length(hit->shading_normal - ns), 1e-8);
    }
    // Ambiguous rays are rare and the test exercised real hits on several objects.
    EXPECT_LT(ambiguous, n / 50) << ambiguous << " ambiguous of " << n;
    EXPECT_GT(hits, n / 2);
    EXPECT_EQ(objects_hit.size(), sc.objects.size());
    std::printf("random rays: %d, unambiguous hits: %d, near-edge (skipped): %d\n", n,
                hits, ambiguous);
}

TEST(EmbreeScene, TRangeSelectsLaterHits) {
    const scene::Scene sc = load(k_mixed_scene, "mixed.json");
    auto es = EmbreeScene::build(sc);
    ASSERT_TRUE(es.has_value()) << es.error().message;
    // Down through the ball centre (0.3, -0.5, 1.2), slightly off-axis: ball front and
    // back, then the receiver at z = -1.
    const Vec3 o(0.3123, -0.4871, 6.0);
    const Vec3 d(0.0, 0.0, -1.0);
    std::vector<std::size_t> objects;
    double t = 0.0;
    for (int k = 0; k < 10; ++k) {
        const auto hit = es->intersect(o, d, t, 1e30);
        if (!hit)
            break;
        const auto bf = brute_force(sc, o, d, t, 1e30, 0.0);
        ASSERT_TRUE(bf.has_value());
        EXPECT_EQ(hit->object, bf->object);
        EXPECT_NEAR(hit->t, bf->t, 1e-9);
        objects.push_back(hit->object);
        t = hit->t + EmbreeScene::min_offset(hit->point);
    }
    ASSERT_GE(objects.size(), 3u);
    EXPECT_EQ(objects.back(), 0u);  // the receiver is last
    EXPECT_EQ(std::count(objects.begin(), objects.end(), 1u), 2);  // ball in and out
}

TEST(EmbreeScene, MinOffsetPreventsSelfIntersection) {
    const scene::Scene sc = load(k_mixed_scene, "mixed.json");
    auto es = EmbreeScene::build(sc);
    ASSERT_TRUE(es.has_value()) << es.error().message;
    std::mt19937_64 rng(99);
    std::normal_distribution<double> gauss(0.0, 1.0);
    int tested = 0;
    for (int i = 0; i < 2000; ++i) {
        Vec3 o, d;
        random_ray(sc, rng, o, d);
        const auto hit = es->intersect(o, d, 0.0, 1e30);
        if (!hit)
            continue;
        // Leave in a random direction on the side of the geometric normal.
        Vec3 w = glm::normalize(Vec3(gauss(rng), gauss(rng), gauss(rng)));
        if (glm::dot(w, hit->geometric_normal) < 0.0)
            w = -w;
        const double t0 = EmbreeScene::min_offset(hit->point);
        const auto next = es->intersect(hit->point, w, t0, 1e30);
        ++tested;
        if (next && next->object == hit->object && next->triangle == hit->triangle)
            ADD_FAILURE() << "self-hit at t = " << next->t << " on ray " << i;
    }
    EXPECT_GT(tested, 500);
}

TEST(EmbreeScene, OcclusionAcrossTheQuad) {
    const scene::Scene sc = load(k_quad_scene, "quad.json");
    auto es = EmbreeScene::build(sc);
    ASSERT_TRUE(es.has_value()) << es.error().message;
    const double eps = 1e-6;
    EXPECT_TRUE(es->occluded(Vec3(0.2, 0.3, 1.0), Vec3(-0.1, 0.1, -1.0), eps));
    EXPECT_TRUE(es->occluded(Vec3(-0.1, 0.1, -1.0), Vec3(0.2, 0.3, 1.0), eps));
    EXPECT_FALSE(es->occluded(Vec3(0.2, 0.3, 1.0), Vec3(-0.1, 0.1, 3.0), eps));
    EXPECT_FALSE(es->occluded(Vec3(3.0, 0.0, 1.0), Vec3(3.0, 0.0, -1.0), eps));  // beside
    // An end point on the quad itself does not occlude (both ends are offset).
    EXPECT_FALSE(es->occluded(Vec3(0.25, -0.5, 0.0), Vec3(0.0, 0.0, 5.0), eps));
    EXPECT_FALSE(es->occluded(Vec3(0.0, 0.0, 5.0), Vec3(0.25, -0.5, 0.0), eps));
    // ... but a blocker just beyond the offset does: from just below the quad.
    EXPECT_TRUE(es->occluded(Vec3(0.25, -0.5, -1e-3), Vec3(0.0, 0.0, 5.0), eps));
    // Coincident ends.
    EXPECT_FALSE(es->occluded(Vec3(0.0, 0.0, 1.0), Vec3(0.0, 0.0, 1.0), eps));
    // Scale awareness: far from the origin the offset grows with float spacing.
    const Vec3 far(1e5, 0.0, 0.0);
    EXPECT_GE(EmbreeScene::offset_for(far, far + Vec3(1.0), 0.0),
              1e5 * std::numeric_limits<float>::epsilon());
    EXPECT_DOUBLE_EQ(EmbreeScene::offset_for(Vec3(0.0), Vec3(0.5), 1e-4), 1e-4);
}

TEST(EmbreeScene, OcclusionAgreesWithBruteForceOnHitPoints) {
    const scene::Scene sc = load(k_mixed_scene, "mixed.json");
    auto es = EmbreeScene::build(sc);
    ASSERT_TRUE(es.has_value()) << es.error().message;
    const Vec3 light = sc.lights[0].position;
    std::mt19937_64 rng(5);
    int checked = 0, shadowed = 0;
    for (int i = 0; i < 1500; ++i) {
        Vec3 o, d;
        random_ray(sc, rng, o, d);
        const auto hit = es->intersect(o, d, 0.0, 1e30);
        if (!hit)
            continue;
        const double eps = 1e-6;
        const double off = EmbreeScene::offset_for(hit->point, light, eps);
        const Vec3 seg = light - hit->point;
        const double len = glm::length(seg);
        // Brute force over the interior of the segment, shrunk/widened as above.
        const auto wide = brute_force(sc, hit->point, seg, off / len, 1.0 - off / len,
                                      k_slack);
        const auto narrow = brute_force(sc, hit->point, seg, 2.0 * off / len,
                                        1.0 - 2.0 * off / len, -k_slack);
        if (wide.has_value() != narrow.has_value())
            continue;  // grazing or near an edge
        ++checked;
        shadowed += narrow.has_value() ? 1 : 0;
        EXPECT_EQ(es->occluded(hit->point, light, eps), narrow.has_value()) << i;
    }
    EXPECT_GT(checked, 500);
    EXPECT_GT(shadowed, 20);
    EXPECT_LT(shadowed, checked);
}

TEST(EmbreeScene, ConcurrentQueriesMatchSerial) {
    const scene::Scene sc = load(k_mixed_scene, "mixed.json");
    auto es = EmbreeScene::build(sc);
    ASSERT_TRUE(es.has_value()) << es.error().message;
    std::mt19937_64 rng(3);
    std::vector<Vec3> os(2000), ds(2000);
    for (std::size_t i = 0; i < os.size(); ++i)
        random_ray(sc, rng, os[i], ds[i]);
    std::vector<double> serial(os.size());
    for (std::size_t i = 0; i < os.size(); ++i) {
        const auto h = es->intersect(os[i], ds[i], 0.0, 1e30);
        serial[i] = h ? h->t : -1.0;
    }
    std::vector<std::vector<double>> results(4, std::vector<double>(os.size()));
    std::vector<std::thread> threads;
    for (std::size_t k = 0; k < results.size(); ++k) {
        threads.emplace_back([&, k] {
            for (std::size_t i = 0; i < os.size(); ++i) {
                const auto h = es->intersect(os[i], ds[i], 0.0, 1e30);
                results[k][i] = h ? h->t : -1.0;
                (void)es->occluded(os[i], os[i] + ds[i], 1e-6);
            }
        });
    }
    for (auto& t : threads)
        t.join();
    for (const auto& r : results)
        EXPECT_EQ(r, serial);
}

TEST(EmbreeScene, EmbreeErrorsBecomeResultErrors) {
    const scene::Scene sc = load(k_quad_scene, "quad.json");
    // A malformed device configuration makes rtcNewDevice fail.
    auto bad = EmbreeScene::build(sc, "threads=abc");
    ASSERT_FALSE(bad.has_value());
    EXPECT_EQ(bad.error().code, ErrorCode::internal);
    EXPECT_NE(bad.error().message.find("quad.json"), std::string::npos)
        << bad.error().message;
    // Non-finite vertices are refused before they reach Embree.
    scene::Scene broken = sc;
    broken.meshes[0].positions[0].x = std::numeric_limits<double>::infinity();
    auto inf = EmbreeScene::build(broken);
    ASSERT_FALSE(inf.has_value());
    EXPECT_EQ(inf.error().code, ErrorCode::invalid_argument);
    // Moving keeps the scene usable.
    auto good = EmbreeScene::build(sc);
    ASSERT_TRUE(good.has_value());
    EmbreeScene moved = std::move(*good);
    EXPECT_TRUE(moved.intersect(Vec3(0, 0, 1), Vec3(0, 0, -1), 0.0, 5.0).has_value());
    EXPECT_EQ(moved.object_count(), 1u);
}

}  // namespace
}  // namespace caustics::render
