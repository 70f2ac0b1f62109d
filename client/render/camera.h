// SPDX-License-Identifier: Apache-2.0
// Perspective pinhole camera from scene::Camera: primary rays through pixels and the
// inverse projection (world point -> continuous pixel coordinates) for light tracing.
#pragma once

#include <optional>

#include "common/geometry/vec.h"
#include "common/scene/scene.h"
#include "common/util/result.h"

namespace caustics::render {

struct Ray {
    Vec3 origin{0.0};
    Vec3 direction{0.0};  // unit length
};

// Image conventions: pixel (x, y) covers [x, x+1) x [y, y+1) in continuous pixel
// coordinates, x to the right, y down; (0, 0) is the top-left corner of the image. The
// image plane sits at distance 1 along the view direction; fov_deg is the full angle
// between the left and right (fov_axis x) or top and bottom (y) image edges, the other
// extent follows from the aspect width / height (square pixels).
class Camera {
public:
    // Fails (invalid_argument) on eye == target, up parallel to the view direction,
    // non-finite values, fov_deg outside (0, 180) or a non-positive width/height.
    static Result<Camera> create(const scene::Camera& camera);

    // Returns the ray from the eye through pixel (x, y) at sub-pixel offset (sx, sy) in
    // [0, 1)^2 ((0.5, 0.5) is the pixel centre).
    Ray generate_ray(int x, int y, double sx, double sy) const;

    // Returns the continuous pixel coordinates of the image point of `p` (the inverse of
    // generate_ray: pixel = floor of each component), or nullopt when p is not strictly
    // in front of the eye or projects outside [0, width) x [0, height).
    std::optional<Vec2> project(const Vec3& p) const;

    // Area of one pixel on the image plane at distance 1 (for importance weights of light
    // tracing splats: W_e = 1 / (pixel_area * cos^3) per unit solid angle).
    double pixel_area() const;

    const Vec3& eye() const { return m_eye; }
    const Vec3& forward() const { return m_forward; }  // unit, towards the target
    const Vec3& right() const { return m_right; }      // unit, image +x
    const Vec3& up() const { return m_up; }            // unit, image -y
    int width() const { return m_width; }
    int height() const { return m_height; }
    double tan_half_x() const { return m_tan_half_x; }
    double tan_half_y() const { return m_tan_half_y; }

private:
    Camera() = default;

    Vec3 m_eye{0.0};
    Vec3 m_forward{0.0, 0.0, -1.0};
    Vec3 m_right{1.0, 0.0, 0.0};
    Vec3 m_up{0.0, 1.0, 0.0};
    int m_width = 1;
    int m_height = 1;
    double m_tan_half_x = 1.0;  // half extent of the image plane at distance 1
    double m_tan_half_y = 1.0;
};

}  // namespace caustics::render
