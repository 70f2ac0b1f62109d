// SPDX-License-Identifier: Apache-2.0
// Internal: a 2-lane double vector (GCC/Clang vector extension) for the hot loops of
// the math library. Lane-wise IEEE operations, so each lane computes exactly what the
// scalar code would (no reassociation, no fused operations introduced). Two lanes
// (one SSE2 register): wider generic vectors are lowered poorly without AVX.
#pragma once

#include <cstdint>
#include <cstring>

namespace caustics::math::detail {

using Vec2 = double __attribute__((vector_size(16)));
using Vec2Bits = std::int64_t __attribute__((vector_size(16)));

inline Vec2 load2(const double* p) {
    Vec2 v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
inline void store2(double* p, Vec2 v) { std::memcpy(p, &v, sizeof v); }
inline Vec2 splat2(double x) { return Vec2{x, x}; }
// |v| lane-wise: clears the sign bits (exactly std::fabs).
inline Vec2 abs2(Vec2 v) {
    constexpr Vec2Bits mask = {INT64_MAX, INT64_MAX};
    return (Vec2)((Vec2Bits)v & mask);
}

}  // namespace caustics::math::detail
