// SPDX-License-Identifier: Apache-2.0
// Pinhole camera: orthonormal view frame, pixel <-> image-plane mapping.
#include "client/render/camera.h"

#include <cmath>
#include <numbers>
#include <string>

#include <glm/geometric.hpp>

namespace caustics::render {

namespace {

bool finite(const Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

Result<Camera> Camera::create(const scene::Camera& camera) {
    if (!finite(camera.eye) || !finite(camera.target) || !finite(camera.up))
        return fail(ErrorCode::invalid_argument, "camera: non-finite eye, target or up");
    if (!(camera.fov_deg > 0.0 && camera.fov_deg < 180.0)) {
        return fail(ErrorCode::invalid_argument,
                    "camera: fov_deg " + std::to_string(camera.fov_deg) +
                        " outside (0, 180)");
    }
    if (camera.width <= 0 || camera.height <= 0)
        return fail(ErrorCode::invalid_argument, "camera: width and height must be > 0");
    const Vec3 view = camera.target - camera.eye;
    const double view_len = glm::length(view);
    if (!(view_len > 0.0))
        return fail(ErrorCode::invalid_argument, "camera: eye equals target");
    Camera out;
    out.m_eye = camera.eye;
    out.m_forward = view / view_len;
    const Vec3 side = glm::cross(out.m_forward, camera.up);
    const double up_len = glm::length(camera.up);
    const double side_len = glm::length(side);
    // sin(angle(view, up)) below 1e-9: no usable frame.
    if (!(up_len > 0.0) || !(side_len > 1e-9 * up_len))
        return fail(ErrorCode::invalid_argument, "camera: up is parallel to the view");
    out.m_right = side / side_len;
    out.m_up = glm::cross(out.m_right, out.m_forward);
    out.m_width = camera.width;
    out.m_height = camera.height;
    const double aspect =
        static_cast<double>(camera.width) / static_cast<double>(camera.height);
    const double t = std::tan(0.5 * camera.fov_deg * std::numbers::pi / 180.0);
    if (camera.fov_axis == scene::FovAxis::x) {
        out.m_tan_half_x = t;
        out.m_tan_half_y = t / aspect;
    } else {
        out.m_tan_half_y = t;
        out.m_tan_half_x = t * aspect;
    }
    return out;
}

Ray Camera::generate_ray(int x, int y, double sx, double sy) const {
    // Normalized device coordinates in [-1, 1], +y up.
    const double nx = 2.0 * (static_cast<double>(x) + sx) / m_width - 1.0;
    const double ny = 1.0 - 2.0 * (static_cast<double>(y) + sy) / m_height;
    const Vec3 d = m_forward + (nx * m_tan_half_x) * m_right + (ny * m_tan_half_y) * m_up;
    return Ray{m_eye, glm::normalize(d)};
}

std::optional<Vec2> Camera::project(const Vec3& p) const {
    const Vec3 d = p - m_eye;
    const double z = glm::dot(d, m_forward);
    if (!(z > 0.0) || !std::isfinite(z))
        return std::nullopt;
    const double nx = glm::dot(d, m_right) / (z * m_tan_half_x);
    const double ny = glm::dot(d, m_up) / (z * m_tan_half_y);
    const double px = 0.5 * (nx + 1.0) * m_width;
    const double py = 0.5 * (1.0 - ny) * m_height;
    if (!(px >= 0.0 && px < m_width && py >= 0.0 && py < m_height))
        return std::nullopt;
    return Vec2(px, py);
}

double Camera::pixel_area() const {
    return (2.0 * m_tan_half_x / m_width) * (2.0 * m_tan_half_y / m_height);
}

}  // namespace caustics::render
