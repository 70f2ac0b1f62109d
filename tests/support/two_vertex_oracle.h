// SPDX-License-Identifier: Apache-2.0
// Brute-force oracle of two-vertex chains light -> T1 -> T2 -> receiver plane: plain
// double ray geometry (reflect / refract, ray-plane hits, barycentrics by normal
// equations) and central-difference irradiance. Deliberately independent of the
// solver's map (common/solve/two_vertex_map.h: dual numbers, Cramer's rule): no duals,
// no intervals, no shared code beyond glm and geometry::Receiver::uv_of.
#pragma once

#include <optional>

#include "common/geometry/receiver.h"
#include "common/geometry/vec.h"
#include "tests/support/forward_oracle.h"

namespace caustics::testing {

struct OracleVertex {
    SpecularTriangle tri;
    SpecularEvent event = SpecularEvent::reflection;
    Real ior = 1.5;
};

struct TwoVertexSetup {
    Vec3 light{0.0};
    geometry::Receiver receiver{};
    OracleVertex first, second;  // first = light side
    bool receiver_two_sided = false;
};

// The ray through (u1, v1) of T1, extended beyond the admissible set (flags below).
struct TwoVertexHit {
    Vec3 x1{0.0}, x2{0.0}, x3{0.0};  // on T1, on T2's plane, on the receiver plane
    Vec3 d0{0.0}, d1{0.0}, d2{0.0};  // unit propagation directions
    Real u2 = 0, v2 = 0, u3 = 0, v3 = 0;
    Real tau1 = 0, tau2 = 0, r = 0;           // signed distances along d1, d2; |x1 - light|
    bool entering1 = true, entering2 = true;  // n . d_in < 0 (T vertices)
    bool sides_ok = false;     // per-vertex side rules, tau1, tau2 > 0, receiver side
    bool inside = false;       // (u1, v1) in T1 and (u2, v2) in T2, closed
    bool admissible = false;   // sides_ok && inside
    bool on_receiver = false;  // (u3, v3) in [0, 1]^2
};

// Returns the extended ray; nullopt where undefined (zero normal, light at x1, TIR at a
// T vertex, a ray parallel to T2's or the receiver's plane). Vertex rules (CONTRACT.md
// "Admissible vertex"), d_in the incident direction, n the interpolated shading normal,
// g the face normal: R needs n . d_in < 0 and (g . -d_in) (g . n) > 0; T enters with
// eta = 1 / ior when n . d_in < 0, else leaves with eta = ior. Receiver side:
// d2 . (edge_u x edge_v) < 0 unless receiver_two_sided.
std::optional<TwoVertexHit> extend_two_vertex(const TwoVertexSetup& setup, Real u1, Real v1);

// The admissible path through (u1, v1), or nullopt (also when T1 is degenerate).
std::optional<TwoVertexHit> trace_two_vertex(const TwoVertexSetup& setup, Real u1, Real v1);

// E = cos(theta1) / r^2 * dA1 / dA3 at the receiver hit of (u1, v1): dA1 = |g1| du1 dv1,
// dA3 = |edge_u x edge_v| |det d(u3, v3)/d(u1, v1)| du1 dv1, central differences at h and
// h/2 combined by Richardson; reliability as irradiance_fd (forward_oracle.h), also
// unreliable where a stencil point switches a vertex's entering side.
IrradianceEstimate two_vertex_irradiance_fd(const TwoVertexSetup& setup, Real u1, Real v1,
                                            const FdOptions& options = {});

}  // namespace caustics::testing
