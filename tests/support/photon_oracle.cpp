// SPDX-License-Identifier: Apache-2.0
// Brute-force two-event photon tracer (photon_oracle.h). Plain double-precision ray
// geometry: Moller-Trumbore intersection, mirror reflection and Snell refraction in
// unit-vector form (pbrt-v4 §9.3).
#include "tests/support/photon_oracle.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <glm/geometric.hpp>

namespace caustics::testing {
namespace {

constexpr Real k_inf = std::numeric_limits<Real>::infinity();

struct Hit {
    Real t = k_inf;
    std::int64_t triangle = -1;  // -1: none
    Real u = 0.0, v = 0.0;
};

// Moller-Trumbore; closed triangle (u, v >= 0, u + v <= 1); t > t_min.
bool intersect(const PhotonTriangle& tri, const Vec3& o, const Vec3& d, Real t_min, Hit& out) {
    const Vec3 e1 = tri.p[1] - tri.p[0], e2 = tri.p[2] - tri.p[0];
    const Vec3 pv = glm::cross(d, e2);
    const Real det = glm::dot(e1, pv);
    if (det == 0.0 || !std::isfinite(det))
        return false;
    const Vec3 tv = o - tri.p[0];
    const Real u = glm::dot(tv, pv) / det;
    if (!(u >= 0.0 && u <= 1.0))
        return false;
    const Vec3 qv = glm::cross(tv, e1);
    const Real v = glm::dot(d, qv) / det;
    if (!(v >= 0.0 && u + v <= 1.0))
        return false;
    const Real t = glm::dot(e2, qv) / det;
    if (!(t > t_min) || !(t < out.t))
        return false;
    out.t = t;
    out.u = u;
    out.v = v;
    return true;
}

Hit nearest(std::span<const PhotonTriangle> scene, const Vec3& o, const Vec3& d, Real t_min,
            std::int64_t skip) {
    Hit hit;
    for (std::size_t k = 0; k < scene.size(); ++k)
        if (static_cast<std::int64_t>(k) != skip && intersect(scene[k], o, d, t_min, hit))
            hit.triangle = static_cast<std::int64_t>(k);
    return hit;
}

// Receiver plane hit with t > t_min inside the closed quad; k_inf if none.
Real receiver_hit(const geometry::Receiver& r, const Vec3& o, const Vec3& d, Real t_min,
                  Vec2& uv) {
    const Vec3 n = r.scaled_normal();
    const Real denom = glm::dot(n, d);
    if (denom == 0.0 || !std::isfinite(denom))
        return k_inf;
    const Real t = glm::dot(n, r.origin - o) / denom;
    if (!(t > t_min))
        return k_inf;
    uv = r.uv_of(o + t * d);
    if (!(uv.x >= 0.0 && uv.x <= 1.0 && uv.y >= 0.0 && uv.y <= 1.0))
        return k_inf;
    return t;
}

}  // namespace

std::vector<std::uint32_t> append_mesh(std::vector<PhotonTriangle>& scene,
                                       const geometry::Mesh& mesh, PhotonMaterial material,
                                       Real ior) {
    std::vector<std::uint32_t> ids;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        if (mesh.is_degenerate(t))
            continue;
        PhotonTriangle tri;
        for (int k = 0; k < 3; ++k) {
            tri.p[static_cast<std::size_t>(k)] = mesh.position(t, k);
            tri.n[static_cast<std::size_t>(k)] = mesh.normal(t, k);
        }
        tri.material = material;
        tri.ior = ior;
        scene.push_back(tri);
        ids.push_back(static_cast<std::uint32_t>(t));
    }
    return ids;
}

PhotonPath trace_photon(std::span<const PhotonTriangle> scene, const Vec3& light,
                        const Vec3& direction, const geometry::Receiver& receiver,
                        const PhotonOptions& options) {
    Real size = glm::length(light) + glm::length(receiver.origin) +
                glm::length(receiver.edge_u) + glm::length(receiver.edge_v);
    for (const PhotonTriangle& t : scene)
        size = std::max(size, glm::length(t.p[0]));
    const Real t_min = 1e-9 * size;
    PhotonPath path;
    Vec3 o = light, d = glm::normalize(direction);
    std::int64_t skip = -1;
    for (;;) {
        const bool last = path.events == options.max_events;
        const Hit hit =
            last && options.last_segment_unoccluded ? Hit{} : nearest(scene, o, d, t_min, skip);
        Vec2 uv(0.0);
        const Real t_receiver = receiver_hit(receiver, o, d, t_min, uv);
        if (t_receiver < hit.t) {
            path.end = PhotonEnd::receiver;
            path.u3 = uv.x;
            path.v3 = uv.y;
            path.receiver_front = glm::dot(d, receiver.scaled_normal()) < 0.0;
            return path;
        }
        if (hit.triangle < 0) {
            path.end = PhotonEnd::escaped;
            return path;
        }
        if (path.events == options.max_events) {
            path.end = PhotonEnd::third_event;
            return path;
        }
        const PhotonTriangle& tri = scene[static_cast<std::size_t>(hit.triangle)];
        PhotonVertex& vx = path.vertex[static_cast<std::size_t>(path.events)];
        vx.triangle = static_cast<std::uint32_t>(hit.triangle);
        vx.u = hit.u;
        vx.v = hit.v;
        vx.x = o + hit.t * d;
        const Vec3 n_raw =
            tri.n[0] + hit.u * (tri.n[1] - tri.n[0]) + hit.v * (tri.n[2] - tri.n[0]);
        if (!(glm::length(n_raw) > 0.0)) {
            path.end = PhotonEnd::inadmissible;
            return path;
        }
        const Vec3 n = glm::normalize(n_raw);
        const Real cos_n = glm::dot(n, d);  // < 0: arriving on the shading-normal side
        if (tri.material == PhotonMaterial::conductor) {
            vx.reflection = true;
            const Vec3 g = glm::cross(tri.p[1] - tri.p[0], tri.p[2] - tri.p[0]);
            const bool geometric_ok =
                !options.geometric_side_rule || glm::dot(g, -d) * glm::dot(g, n) > 0.0;
            if (!(cos_n < 0.0) || !geometric_ok) {
                path.end = PhotonEnd::inadmissible;
                return path;
            }
            d = d - 2.0 * cos_n * n;
        } else {
            vx.reflection = false;
            vx.entering = cos_n < 0.0;
            const Vec3 m = vx.entering ? n : -n;  // normal on the incident side
            const Real c = vx.entering ? -cos_n : cos_n;
            const Real eta = vx.entering ? 1.0 / tri.ior : tri.ior;
            const Real k = 1.0 - eta * eta * (1.0 - c * c);
            if (k < 0.0) {
                path.end = PhotonEnd::total_internal_reflection;
                return path;
            }
            d = glm::normalize(eta * d + (eta * c - std::sqrt(k)) * m);
        }
        ++path.events;
        o = vx.x;
        skip = hit.triangle;
    }
}

Vec3 direction_towards_sphere(const Vec3& light, const Vec3& centre, Real radius, Real xi1,
                              Real xi2) {
    const Vec3 axis_vec = centre - light;
    const Real dist = glm::length(axis_vec);
    const Vec3 w = axis_vec / dist;
    const Real sin_max = std::min<Real>(1.0, radius / dist);
    const Real cos_max = std::sqrt(std::max<Real>(0.0, 1.0 - sin_max * sin_max));
    // Uniform in solid angle: cos theta uniform in [cos_max, 1].
    const Real cos_t = 1.0 - xi1 * (1.0 - cos_max);
    const Real sin_t = std::sqrt(std::max<Real>(0.0, 1.0 - cos_t * cos_t));
    const Real phi = 2.0 * std::numbers::pi * xi2;
    const Vec3 a = std::fabs(w.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
    const Vec3 u = glm::normalize(glm::cross(a, w)), v = glm::cross(w, u);
    return cos_t * w + sin_t * (std::cos(phi) * u + std::sin(phi) * v);
}

}  // namespace caustics::testing
