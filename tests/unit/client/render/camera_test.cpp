// SPDX-License-Identifier: Apache-2.0
// Tests for the pinhole camera: centre ray towards the target, edge and corner angles
// equal to the fov, y down, project(generate_ray) round trips, invalid cameras.
#include "client/render/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include <glm/geometric.hpp>

namespace caustics::render {
namespace {

double angle_between(const Vec3& a, const Vec3& b) {
    // atan2 form: accurate for small and large angles.
    return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

double deg(double radians) { return radians * 180.0 / std::numbers::pi; }

scene::Camera make(scene::FovAxis axis, int w, int h, double fov) {
    scene::Camera c;
    c.eye = Vec3(1.0, 2.0, 6.0);
    c.target = Vec3(-0.5, 0.25, 0.0);
    c.up = Vec3(0.1, 1.0, 0.0);
    c.fov_deg = fov;
    c.fov_axis = axis;
    c.width = w;
    c.height = h;
    return c;
}

TEST(Camera, CentreRayPointsAtTarget) {
    for (auto axis : {scene::FovAxis::x, scene::FovAxis::y}) {
        const scene::Camera sc = make(axis, 640, 480, 45.0);
        auto cam = Camera::create(sc);
        ASSERT_TRUE(cam.has_value()) << cam.error().message;
        // Even sizes: the centre is the corner shared by the four middle pixels.
        const Ray r = cam->generate_ray(320, 240, 0.0, 0.0);
        EXPECT_EQ(r.origin, sc.eye);
        EXPECT_NEAR(glm::length(r.direction), 1.0, 1e-15);
        EXPECT_LT(angle_between(r.direction, sc.target - sc.eye), 1e-12);
        // Odd sizes: the centre of the middle pixel.
        auto odd = Camera::create(make(axis, 81, 41, 60.0));
        ASSERT_TRUE(odd.has_value());
        const Ray ro = odd->generate_ray(40, 20, 0.5, 0.5);
        EXPECT_LT(angle_between(ro.direction, sc.target - sc.eye), 1e-12);
    }
}

TEST(Camera, EdgeAndCornerRaysHaveTheFovAngle) {
    const int w = 640, h = 360;
    for (double fov : {10.0, 45.0, 90.0, 150.0}) {
        // fov along x: left edge to right edge (at mid height) spans fov.
        auto cx = Camera::create(make(scene::FovAxis::x, w, h, fov));
        ASSERT_TRUE(cx.has_value());
        const Ray left = cx->generate_ray(0, h / 2, 0.0, 0.0);
        const Ray right = cx->generate_ray(w, h / 2, 0.0, 0.0);  // x = w: the right edge
        EXPECT_NEAR(deg(angle_between(left.direction, right.direction)), fov, 1e-10);
        // The vertical extent follows the aspect: tan(fov_y/2) = tan(fov_x/2) * h / w.
        const Ray top = cx->generate_ray(w / 2, 0, 0.0, 0.0);
        const Ray bottom = cx->generate_ray(w / 2, h, 0.0, 0.0);
        const double t = std::tan(0.5 * fov * std::numbers::pi / 180.0);
        const double fov_y = deg(2.0 * std::atan(t * h / w));
        EXPECT_NEAR(deg(angle_between(top.direction, bottom.direction)), fov_y, 1e-10);
        // Corner: angle to the axis is atan(sqrt(tx^2 + ty^2)).
        const Ray corner = cx->generate_ray(0, 0, 0.0, 0.0);
        const double ty = t * h / w;
        EXPECT_NEAR(angle_between(corner.direction, cx->forward()),
                    std::atan(std::sqrt(t * t + ty * ty)), 1e-12);
        // Opposite corners are symmetric about the axis.
        const Ray far_corner = cx->generate_ray(w, h, 0.0, 0.0);
        EXPECT_NEAR(angle_between(corner.direction, cx->forward()),
                    angle_between(far_corner.direction, cx->forward()), 1e-12);

        // fov along y: top edge to bottom edge spans fov.
        auto cy = Camera::create(make(scene::FovAxis::y, w, h, fov));
        ASSERT_TRUE(cy.has_value());
        const Ray ty0 = cy->generate_ray(w / 2, 0, 0.0, 0.0);
        const Ray ty1 = cy->generate_ray(w / 2, h, 0.0, 0.0);
        EXPECT_NEAR(deg(angle_between(ty0.direction, ty1.direction)), fov, 1e-10);
    }
}

TEST(Camera, YGoesDownAndXGoesRight) {
    auto cam = Camera::create(make(scene::FovAxis::x, 100, 100, 60.0));
    ASSERT_TRUE(cam.has_value());
    const Ray top = cam->generate_ray(50, 0, 0.5, 0.5);
    const Ray bottom = cam->generate_ray(50, 99, 0.5, 0.5);
    EXPECT_GT(glm::dot(top.direction, cam->up()), 0.0);
    EXPECT_LT(glm::dot(bottom.direction, cam->up()), 0.0);
    const Ray left = cam->generate_ray(0, 50, 0.5, 0.5);
    EXPECT_LT(glm::dot(left.direction, cam->right()), 0.0);
    // The world up vector maps to image up.
    EXPECT_GT(glm::dot(cam->up(), Vec3(0.1, 1.0, 0.0)), 0.0);
}

TEST(Camera, ProjectInvertsGenerateRay) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (auto axis : {scene::FovAxis::x, scene::FovAxis::y}) {
        const int w = 320, h = 200;
        auto cam = Camera::create(make(axis, w, h, 70.0));
        ASSERT_TRUE(cam.has_value());
        for (int i = 0; i < 2000; ++i) {
            const int x = static_cast<int>(unit(rng) * w);
            const int y = static_cast<int>(unit(rng) * h);
            const double sx = unit(rng), sy = unit(rng);
            const Ray r = cam->generate_ray(x, y, sx, sy);
            const double dist = 0.1 + 50.0 * unit(rng);
            const auto px = cam->project(r.origin + dist * r.direction);
            ASSERT_TRUE(px.has_value()) << x << "," << y;
            EXPECT_NEAR(px->x, x + sx, 1e-9);
            EXPECT_NEAR(px->y, y + sy, 1e-9);
            // And back: the ray through the projected point is the same ray.
            const Ray back = cam->generate_ray(0, 0, px->x, px->y);
            EXPECT_LT(angle_between(back.direction, r.direction), 1e-12);
        }
    }
}

TEST(Camera, ProjectRejectsBehindAndOutside) {
    auto cam = Camera::create(make(scene::FovAxis::x, 64, 48, 40.0));
    ASSERT_TRUE(cam.has_value());
    EXPECT_FALSE(cam->project(cam->eye() - cam->forward()).has_value());
    EXPECT_FALSE(cam->project(cam->eye()).has_value());
    const Vec3 aside = cam->eye() + cam->forward() + 5.0 * cam->right();
    EXPECT_FALSE(cam->project(aside).has_value());
    EXPECT_TRUE(cam->project(cam->eye() + 3.0 * cam->forward()).has_value());
}

TEST(Camera, PixelAreaTilesTheImagePlane) {
    auto cam = Camera::create(make(scene::FovAxis::x, 64, 48, 40.0));
    ASSERT_TRUE(cam.has_value());
    EXPECT_NEAR(cam->pixel_area() * 64 * 48,
                4.0 * cam->tan_half_x() * cam->tan_half_y(), 1e-14);
}

TEST(Camera, RejectsInvalidCameras) {
    scene::Camera c = make(scene::FovAxis::x, 64, 48, 40.0);
    c.target = c.eye;
    EXPECT_FALSE(Camera::create(c).has_value());
    c = make(scene::FovAxis::x, 64, 48, 40.0);
    c.up = c.target - c.eye;
    EXPECT_FALSE(Camera::create(c).has_value());
    c = make(scene::FovAxis::x, 64, 48, 180.0);
    EXPECT_FALSE(Camera::create(c).has_value());
    c = make(scene::FovAxis::x, 0, 48, 40.0);
    EXPECT_FALSE(Camera::create(c).has_value());
    EXPECT_TRUE(Camera::create(scene::Camera{}).has_value());  // the scene defaults
}

}  // namespace
}  // namespace caustics::render
