// SPDX-License-Identifier: Apache-2.0
#include "client/render/area_light.h"

#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

namespace caustics::render {

double area_light_area(const scene::AreaLight& light) {
    if (light.shape == scene::AreaLightShape::quad)
        return light.quad.area();
    return 4.0 * std::numbers::pi * light.radius * light.radius;
}

AreaLightSample sample_area_light(const scene::AreaLight& light, double xi1, double xi2) {
    AreaLightSample s;
    s.area = area_light_area(light);
    if (light.shape == scene::AreaLightShape::quad) {
        s.point = light.quad.point(xi1, xi2);
        s.normal = light.quad.normal();
        return s;
    }
    // Uniform on the sphere (Archimedes: z uniform in [-1, 1]).
    const double z = 1.0 - 2.0 * xi1;
    const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = 2.0 * std::numbers::pi * xi2;
    s.normal = Vec3(rho * std::cos(phi), rho * std::sin(phi), z);
    s.point = light.center + light.radius * s.normal;
    return s;
}

namespace {

// Ray / quad (front side only): t = n . (origin_q - o) / n . d with n . d < 0, then the
// hit's (u, v) in [0, 1]^2.
std::optional<double> hit_quad(const geometry::Receiver& q, const Vec3& o, const Vec3& d) {
    const Vec3 n = q.scaled_normal();
    const double nd = glm::dot(n, d);
    if (!(nd < 0.0))
        return std::nullopt;
    const double t = glm::dot(n, q.origin - o) / nd;
    const Vec2 uv = q.uv_of(o + t * d);
    if (!(uv.x >= 0.0 && uv.x <= 1.0 && uv.y >= 0.0 && uv.y <= 1.0))
        return std::nullopt;
    return t;
}

// Ray / sphere from outside: the smaller root of |o + t d - c|^2 = r^2, computed as
// q = -(b + sign(b) sqrt(disc)) / 2, roots q / a and c0 / q (no cancellation).
std::optional<double> hit_sphere(const Vec3& c, double r, const Vec3& o, const Vec3& d) {
    const Vec3 oc = o - c;
    const double c0 = glm::dot(oc, oc) - r * r;
    if (!(c0 > 0.0))
        return std::nullopt;  // on or inside the sphere: its inside emits nothing
    const double a = glm::dot(d, d), b = 2.0 * glm::dot(oc, d);
    const double disc = b * b - 4.0 * a * c0;
    if (!(disc >= 0.0) || !(b < 0.0))
        return std::nullopt;  // misses, or the sphere is behind the origin
    const double q = -0.5 * (b - std::sqrt(disc));
    return std::min(q / a, c0 / q);
}

}  // namespace

std::optional<EmitterHit> nearest_emitter(const scene::Scene& scene, const Vec3& origin,
                                          const Vec3& dir, double t_min, double t_max) {
    std::optional<EmitterHit> best;
    for (std::size_t l = 0; l < scene.area_lights.size(); ++l) {
        const scene::AreaLight& light = scene.area_lights[l];
        const std::optional<double> t =
            light.shape == scene::AreaLightShape::quad
                ? hit_quad(light.quad, origin, dir)
                : hit_sphere(light.center, light.radius, origin, dir);
        if (t && *t > t_min && *t < t_max && (!best || *t < best->t))
            best = EmitterHit{*t, l};
    }
    return best;
}

}  // namespace caustics::render
