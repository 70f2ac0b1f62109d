// SPDX-License-Identifier: Apache-2.0
// Pinhole camera: orthonormal view frame, pixel <-> image-plane mapping.
#include "client/render/camera.h"

#include <cmath>
#include <numbers>
#include <string>

#include <glm/geometric.hpp>

namespace caustics::render {

namespace {

bool finite(const Vec3 &v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

Result<Camera> Camera::create(const scene::Camera &camera) {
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
    out.eye_ = camera.eye;
    out.forward_ = view / view_len;
    const Vec3 side = glm::cross(out.forward_, camera.up);
    const double up_len = glm::length(camera.up);
    const double side_len = glm::length(side);
    // sin(angle(view, up)) below 1e-9: no usable frame.
    if (!(up_len > 0.0) || !(side_len > 1e-9 * up_len))
        return fail(ErrorCode::invalid_argument, "camera: up is parallel to the view");
    out.right_ = side / side_len;
    out.up_ = glm::cross(out.right_, out.forward_);
    out.width_ = camera.width;
    out.height_ = camera.height;
    const double aspect =
        static_cast<double>(camera.width) / static_cast<double>(camera.height);
    const double t = std::tan(0.5 * camera.fov_deg * std::numbers::pi / 180.0);
    if (camera.fov_axis == scene::FovAxis::x) {
        out.tan_half_x_ = t;
        out.tan_half_y_ = t / aspect;
    } else {
        out.tan_half_y_ = t;
        out.tan_half_x_ = t * aspect;
    }
    return out;
}

Ray Camera::generate_ray(int x, int y, double sx, double sy) const {
    // Normalized device coordinates in [-1, 1], +y up.
    const double nx = 2.0 * (static_cast<double>(x) + sx) / width_ - 1.0;
    const double ny = 1.0 - 2.0 * (static_cast<double>(y) + sy) / height_;
    const Vec3 d = forward_ + (nx * tan_half_x_) * right_ + (ny * tan_half_y_) * up_;
    return Ray{eye_, glm::normalize(d)};
}

std::optional<Vec2> Camera::project(const Vec3 &p) const {
    const Vec3 d = p - eye_;
    const double z = glm::dot(d, forward_);
    if (!(z > 0.0) || !std::isfinite(z))
        return std::nullopt;
    const double nx = glm::dot(d, right_) / (z * tan_half_x_);
    const double ny = glm::dot(d, up_) / (z * tan_half_y_);
    const double px = 0.5 * (nx + 1.0) * width_;
    const double py = 0.5 * (1.0 - ny) * height_;
    if (!(px >= 0.0 && px < width_ && py >= 0.0 && py < height_))
        return std::nullopt;
    return Vec2(px, py);
}

double Camera::pixel_area() const {
    return (2.0 * tan_half_x_ / width_) * (2.0 * tan_half_y_ / height_);
}

}  // namespace caustics::render
