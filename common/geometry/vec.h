// SPDX-License-Identifier: Apache-2.0
// Scalar and vector types. Bounds are computed in double precision (Real); the Embree
// boundary converts to float, rounding bounds outward (STYLE.md, naming).
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace caustics {

using Real = double;
using Vec2 = glm::dvec2;
using Vec3 = glm::dvec3;

}  // namespace caustics
