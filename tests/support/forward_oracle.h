// SPDX-License-Identifier: Apache-2.0
// Brute-force oracle: one-bounce forward map and finite-difference irradiance.
#pragma once

#include <array>
#include <cstddef>
#include <optional>

#include "common/geometry/mesh.h"
#include "common/geometry/receiver.h"
#include "common/geometry/vec.h"

// Deliberately independent of the bounder: no Bernstein basis, no rational formulation.
// Everything is plain double-precision ray geometry plus central differences, so that the
// bound tests compare two unrelated computations of the same quantity.
namespace caustics::testing {

// The single specular event of a one-bounce chain (CONTRACT.md names them R and T).
enum class SpecularEvent { reflection, refraction };

// A specular triangle: corner positions and corner shading normals (any length). With
// barycentrics (u, v), u, v >= 0, u + v <= 1:
//   x1(u, v) = P0 + u (P1 - P0) + v (P2 - P0),  n(u, v) = N0 + u (N1 - N0) + v (N2 - N0);
// n is normalized only where a direction is needed.
struct SpecularTriangle {
    std::array<Vec3, 3> p{};
    std::array<Vec3, 3> n{};

    Vec3 point(Real u, Real v) const {
        return p[0] + u * (p[1] - p[0]) + v * (p[2] - p[0]);
    }
    // Returns the interpolated, unnormalized shading normal n(u, v).
    Vec3 shading_normal(Real u, Real v) const {
        return n[0] + u * (n[1] - n[0]) + v * (n[2] - n[0]);
    }
    // Returns g = (P1 - P0) x (P2 - P0) (length = dA1 / (du dv) = twice the area).
    Vec3 geometric_normal() const;
    // True when geometry::Triangle::is_degenerate() holds for the corners.
    bool is_degenerate() const;
};

// Returns triangle `tri` of `mesh` (its positions and unit corner normals).
SpecularTriangle specular_triangle(const geometry::Mesh& mesh, std::size_t tri);

// One light / receiver / chain configuration. `ior` is the object's index of refraction
// (any positive value; only used for refraction). `res` is the receiver grid resolution.
struct OracleSetup {
    Vec3 light{0.0};
    geometry::Receiver receiver{};
    int res = 1;
    SpecularEvent event = SpecularEvent::reflection;
    Real ior = 1.5;
};

// The ray through (u, v), extended smoothly beyond the admissible set (flags below).
struct ForwardHit {
    Vec3 x1{0.0};   // point on the triangle
    Vec3 x2{0.0};   // hit on the receiver's (infinite) plane
    Real u2 = 0.0;  // receiver coordinates of x2
    Real v2 = 0.0;
    Real tau = 0.0;            // x2 = x1 + tau * outgoing (outgoing is unit: a distance)
    Real r = 0.0;              // |x1 - light|
    Vec3 incident{0.0};        // unit, light -> x1
    Vec3 outgoing{0.0};        // unit, reflected / refracted
    Vec3 shading_normal{0.0};  // unit n(u, v), as interpolated (not flipped)
    Real eta = 1.0;        // relative IOR used by Snell: 1 / ior entering, ior exiting
    bool entering = true;  // light on the shading-normal side (n . d0 < 0)
    bool side_ok = false;  // event-specific light-side rule (see trace_one_bounce)
    bool on_receiver = false;  // tau > 0 and (u2, v2) in [0, 1]^2
};

// Returns the ray through barycentrics (u, v) WITHOUT the admissibility tests (u, v may
// lie outside the triangle: finite differences step across edges). Returns nullopt only
// where the map is undefined: zero shading normal, light at x1, total internal
// reflection, or an outgoing ray parallel to the receiver plane.
std::optional<ForwardHit> extend_one_bounce(const SpecularTriangle& tri, Real u, Real v,
                                            const OracleSetup& setup);

// Returns the admissible path through (u, v), or nullopt. Admissible iff all hold:
//   * the triangle is not degenerate (geometry::Triangle::is_degenerate) and
//     u >= 0, v >= 0, u + v <= 1;
//   * R: n . d0 < 0 (light on the shading-normal side) AND (g . (pL - x1)) (g . n) > 0
//     (light on the geometric side the shading normal points to); d1 = reflect(d0, n^);
//   * T: no side rule. n . d0 < 0 enters (eta = 1 / ior) else exits (eta = ior, normal
//     flipped); rejected on total internal reflection, 1 - eta^2 (1 - cos^2) < 0;
//   * the ray x1 + tau d1 meets the receiver plane with tau > 0 at (u2, v2) in [0, 1]^2
//     (closed). Receiver facing side and visibility are NOT tested.
std::optional<ForwardHit> trace_one_bounce(const SpecularTriangle& tri, Real u, Real v,
                                           const OracleSetup& setup);
// The same with the configuration spelled out (brief's signature).
std::optional<ForwardHit> trace_one_bounce(const SpecularTriangle& tri, Real u, Real v,
                                           const Vec3& light,
                                           const geometry::Receiver& receiver,
                                           SpecularEvent event, Real ior);

// Finite-difference parameters: barycentric step h (relative to the triangle by
// construction) and the h, h/2, Richardson spread above which an estimate is unreliable.
struct FdOptions {
    Real step = 1e-4;
    Real reliable_rel_tol = 0.01;
};

struct IrradianceEstimate {
    Real value = 0.0;        // Richardson-extrapolated E (unit intensity)
    Real error = 0.0;        // estimated absolute error (|E_rich - E(h/2)| + roundoff)
    Real discrepancy = 0.0;  // (max - min) / min of E(h), E(h/2), E_rich
    bool reliable = false;   // stencil smooth and discrepancy <= reliable_rel_tol
};

// Returns the irradiance at the receiver hit of (u, v) for unit intensity, Fresnel and
// visibility 1:  E = cos(theta1) / r^2 * dA1 / dA2, cos(theta1) = |g^ . d0^|,
// dA1 = |g| du dv, dA2 = |dx2/du x dx2/dv| du dv (central differences at h and h/2,
// Richardson-combined). Zero-area triangle: value 0, reliable. Unreliable where the
// stencil meets an undefined point or an enter/exit switch, where dA2 is zero or not
// finite (fold), or where E(h), E(h/2) and E_rich spread by more than reliable_rel_tol.
// Does not test admissibility of (u, v) itself.
IrradianceEstimate irradiance_fd(const SpecularTriangle& tri, Real u, Real v,
                                 const OracleSetup& setup, const FdOptions& options = {});

}  // namespace caustics::testing
