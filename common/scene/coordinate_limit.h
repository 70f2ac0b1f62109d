// SPDX-License-Identifier: Apache-2.0
// The one limit on world-space coordinates (light positions, receiver quads, mesh
// positions after their transform), shared by the scene parser and the server's spec and
// mesh checks so that both accept the same scenes.
//
// Why: the bounder multiplies coordinates in its polynomials; finite but huge values
// (a light at x = 1e300) overflow to inf/NaN and stopped caustics-server and
// caustics-bounds on an internal check (issue 14, found by server_fuzz_test). 1e9 leaves
// ample room (1e9^8 = 1e72) and covers any real scene in metres or millimetres.
#pragma once

#include <cmath>
#include <string>

#include "common/geometry/vec.h"

namespace caustics::scene {

inline constexpr double k_max_coordinate = 1e9;

// Returns true when every component of `v` is finite and at most k_max_coordinate in
// magnitude.
inline bool within_coordinate_limit(const Vec3& v) {
    return std::abs(v.x) <= k_max_coordinate && std::abs(v.y) <= k_max_coordinate &&
           std::abs(v.z) <= k_max_coordinate;
}

// The message for a value outside the limit.
inline std::string coordinate_limit_message() {
    return "beyond the coordinate limit (|x|, |y|, |z| <= 1e9, and finite)";
}

}  // namespace caustics::scene
