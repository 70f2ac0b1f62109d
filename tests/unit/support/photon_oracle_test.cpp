// SPDX-License-Identifier: Apache-2.0
// The two-event photon tracer (tests/support/photon_oracle.h) against closed-form optics:
// a flat glass plate (lateral shift, exit parallel to entry), a flat mirror (image of the
// light), total internal reflection, the conductor side rules, occlusion after the last
// event and the direction sampler.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <glm/geometric.hpp>

#include "tests/support/photon_oracle.h"

namespace caustics::testing {
namespace {

// A horizontal square at height y (x, z in [-5, 5]) as two triangles with normal `n`
// (+-y) and the geometric normal along it.
void add_square(std::vector<PhotonTriangle>& scene, double y, const Vec3& n, PhotonMaterial m,
                double ior = 1.5) {
    const Vec3 a(-5, y, -5), b(5, y, -5), c(5, y, 5), d(-5, y, 5);  // (a, b, c): g = -y
    if (n.y < 0.0) {
        scene.push_back({{a, b, c}, {n, n, n}, m, ior});
        scene.push_back({{a, c, d}, {n, n, n}, m, ior});
    } else {
        scene.push_back({{a, c, b}, {n, n, n}, m, ior});
        scene.push_back({{a, d, c}, {n, n, n}, m, ior});
    }
}

// Receiver: the horizontal square at height y, x, z in [-4, 4].
geometry::Receiver receiver_at(double y) {
    return {Vec3(-4, y, -4), Vec3(0, 0, 8), Vec3(8, 0, 0)};
}

TEST(PhotonOracle, GlassPlateShiftsTheRayAndExitsParallel) {
    std::vector<PhotonTriangle> scene;
    add_square(scene, 1.0, Vec3(0, 1, 0), PhotonMaterial::dielectric);   // top, outward up
    add_square(scene, 0.5, Vec3(0, -1, 0), PhotonMaterial::dielectric);  // bottom, outward down
    const Vec3 light(0.1, 3.0, -0.2);
    const geometry::Receiver rec = receiver_at(0.0);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> xi(-0.8, 0.8);
    for (int k = 0; k < 200; ++k) {
        const Vec3 d = glm::normalize(Vec3(xi(rng), -1.0, xi(rng)));
        const PhotonPath p = trace_photon(scene, light, d, rec);
        ASSERT_EQ(p.end, PhotonEnd::receiver);
        ASSERT_EQ(p.events, 2);
        EXPECT_FALSE(p.vertex[0].reflection);
        EXPECT_TRUE(p.vertex[0].entering);
        EXPECT_FALSE(p.vertex[1].entering);
        EXPECT_LE(p.vertex[0].triangle, 1u);
        EXPECT_GE(p.vertex[1].triangle, 2u);
        // Closed form: Snell on the horizontal component, |h_in| = |h| / 1.5.
        const Vec3 x1 = light + (1.0 - light.y) / d.y * d;
        const Vec3 h(d.x / 1.5, 0.0, d.z / 1.5);
        const Vec3 inside = h - Vec3(0, std::sqrt(1.0 - glm::dot(h, h)), 0);
        const Vec3 x2 = x1 + (0.5 - 1.0) / inside.y * inside;
        const Vec3 x3 = x2 + (0.0 - 0.5) / d.y * d;  // parallel to the entry ray
        EXPECT_NEAR(glm::length(p.vertex[0].x - x1), 0.0, 1e-12);
        EXPECT_NEAR(glm::length(p.vertex[1].x - x2), 0.0, 1e-12);
        const Vec2 uv = rec.uv_of(x3);
        EXPECT_NEAR(p.u3, uv.x, 1e-12);
        EXPECT_NEAR(p.v3, uv.y, 1e-12);
        EXPECT_TRUE(p.receiver_front);
    }
}

TEST(PhotonOracle, MirrorReflectsOnItsFrontSideOnly) {
    std::vector<PhotonTriangle> scene;
    add_square(scene, 1.0, Vec3(0, 1, 0), PhotonMaterial::conductor);
    // Receiver above at y = 2, facing down.
    const geometry::Receiver rec{Vec3(-4, 2, -4), Vec3(8, 0, 0), Vec3(0, 0, 8)};
    const Vec3 light(0.3, 1.5, 0.1);
    const Vec3 target(-0.4, 1.0, 0.6);
    const PhotonPath p = trace_photon(scene, light, target - light, rec);
    ASSERT_EQ(p.end, PhotonEnd::receiver);
    ASSERT_EQ(p.events, 1);
    EXPECT_TRUE(p.vertex[0].reflection);
    // The reflected ray comes from the light's image (0.3, 0.5, 0.1) through the target.
    const Vec3 image(0.3, 0.5, 0.1);
    const Vec3 x = target + (2.0 - target.y) / (target.y - image.y) * (target - image);
    const Vec2 uv = rec.uv_of(x);
    EXPECT_NEAR(p.u3, uv.x, 1e-12);
    EXPECT_NEAR(p.v3, uv.y, 1e-12);
    EXPECT_TRUE(p.receiver_front);
    // From below the mirror (its back side): absorbed.
    const PhotonPath back = trace_photon(scene, Vec3(0.3, 0.2, 0.1), Vec3(0, 1, 0), rec);
    EXPECT_EQ(back.end, PhotonEnd::inadmissible);
}

TEST(PhotonOracle, GeometricSideRuleOfConductors) {
    // Plane y = 1 with g = +y and shading normals tilted 80 degrees towards +x; the light
    // below the plane but on the shading-normal side (n . w_prev > 0, g . w_prev < 0).
    std::vector<PhotonTriangle> scene;
    const Vec3 n(std::sin(1.396), std::cos(1.396), 0.0);
    scene.push_back({{Vec3(-5, 1, -5), Vec3(5, 1, 5), Vec3(5, 1, -5)},
                     {n, n, n},
                     PhotonMaterial::conductor,
                     1.0});
    const geometry::Receiver wall{Vec3(3, 0, -4), Vec3(0, 0, 8), Vec3(0, 4, 0)};
    const Vec3 hit(0.5, 1.0, -0.5);
    const Vec3 light = hit + 2.0 * glm::normalize(Vec3(1.0, -0.1, 0.0));
    EXPECT_EQ(trace_photon(scene, light, hit - light, wall).end, PhotonEnd::inadmissible);
    PhotonOptions weak;
    weak.geometric_side_rule = false;
    const PhotonPath p = trace_photon(scene, light, hit - light, wall, weak);
    EXPECT_EQ(p.end, PhotonEnd::receiver);
    EXPECT_EQ(p.events, 1);
}

TEST(PhotonOracle, TotalInternalReflectionEndsThePhoton) {
    // Light below a glass interface whose normal points up: leaving, eta = 1.5.
    std::vector<PhotonTriangle> scene;
    add_square(scene, 1.0, Vec3(0, 1, 0), PhotonMaterial::dielectric);
    const geometry::Receiver rec = receiver_at(3.0);
    const Vec3 light(0.0, 0.0, 0.0);
    // Incidence 60 degrees > critical 41.8: TIR. 30 degrees: transmitted, events 1.
    const PhotonPath tir =
        trace_photon(scene, light, Vec3(std::sin(1.047), std::cos(1.047), 0), rec);
    EXPECT_EQ(tir.end, PhotonEnd::total_internal_reflection);
    const PhotonPath ok = trace_photon(scene, light, Vec3(0.5, std::sqrt(0.75), 0), rec);
    EXPECT_EQ(ok.end, PhotonEnd::receiver);
    EXPECT_EQ(ok.events, 1);
    EXPECT_FALSE(ok.vertex[0].entering);
}

TEST(PhotonOracle, OcclusionAfterTheLastEvent) {
    // Mirror at y = 1, then a blocker at y = 1.5 in front of the receiver at y = 2.
    std::vector<PhotonTriangle> scene;
    add_square(scene, 1.0, Vec3(0, 1, 0), PhotonMaterial::conductor);
    scene.push_back({{Vec3(-5, 1.5, -5), Vec3(5, 1.5, -5), Vec3(0, 1.5, 5)},
                     {Vec3(0, -1, 0), Vec3(0, -1, 0), Vec3(0, -1, 0)},
                     PhotonMaterial::dielectric,
                     1.5});
    const geometry::Receiver rec{Vec3(-4, 2, -4), Vec3(8, 0, 0), Vec3(0, 0, 8)};
    const Vec3 light(0.3, 1.2, 0.1), dir(0.0, -1.0, 0.05);
    PhotonOptions one;
    one.max_events = 1;
    EXPECT_EQ(trace_photon(scene, light, dir, rec, one).end, PhotonEnd::third_event);
    one.last_segment_unoccluded = true;
    const PhotonPath p = trace_photon(scene, light, dir, rec, one);
    EXPECT_EQ(p.end, PhotonEnd::receiver);
    EXPECT_EQ(p.events, 1);
}

TEST(PhotonOracle, DirectionsStayInTheSphereCone) {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> xi(0.0, 1.0);
    const Vec3 light(1, 2, -2), centre(0, 1, 0);
    const double radius = 0.7, cos_max = std::sqrt(1.0 - radius * radius / 6.0);
    Vec3 mean(0.0);
    for (int k = 0; k < 20000; ++k) {
        const Vec3 d = direction_towards_sphere(light, centre, radius, xi(rng), xi(rng));
        ASSERT_NEAR(glm::length(d), 1.0, 1e-12);
        ASSERT_GE(glm::dot(d, glm::normalize(centre - light)), cos_max - 1e-12);
        mean += d;
    }
    EXPECT_GT(glm::dot(glm::normalize(mean), glm::normalize(centre - light)), 0.9999);
}

}  // namespace
}  // namespace caustics::testing
