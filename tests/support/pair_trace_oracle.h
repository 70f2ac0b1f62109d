// SPDX-License-Identifier: Apache-2.0
// Brute-force oracle for two-vertex chains: plain double ray geometry through an ordered
// triangle pair (light -> T1 -> T2 -> receiver) and central-difference irradiance.
#pragma once

#include <optional>
#include <vector>

#include "common/geometry/receiver.h"
#include "common/geometry/vec.h"
#include "tests/support/forward_oracle.h"

// Deliberately independent of the bounder (no homogeneous forms, no intervals): unit
// directions, reflect / refract per vertex, plane hits, finite differences.
namespace caustics::testing {

struct PairOracleSetup {
    Vec3 light{0.0};
    geometry::Receiver receiver{};
    int res = 1;
    SpecularEvent first = SpecularEvent::refraction, second = SpecularEvent::refraction;
    Real ior1 = 1.5, ior2 = 1.5;
};

// The ray through T1's (u1, v1), extended smoothly (no admissibility tests).
struct PairHit {
    Vec3 x1{0.0}, x2{0.0}, x3{0.0};
    Real u2 = 0.0, v2 = 0.0;  // barycentrics of x2 on T2's plane
    Real u3 = 0.0, v3 = 0.0;  // receiver coordinates of x3
    Real tau1 = 0.0, tau2 = 0.0;
    Real r = 0.0;                       // |x1 - light|
    Vec3 d0{0.0}, d1{0.0}, d2{0.0};     // unit
    bool entering1 = true, entering2 = true;
    bool side_ok = false;      // R vertices: front side, geometric side consistent
    bool admissible = false;   // side_ok, tau1, tau2 > 0, (u2, v2) in T2, (u3, v3) in [0,1]^2
};

// Returns the two-vertex ray through (u1, v1), or nullopt where it is undefined (zero
// normal, TIR at a vertex, a ray parallel to the next plane). Admissibility (CONTRACT
// "Admissible vertex"): R needs n . d_in < 0 and (g . d_in)(g . n) < 0; T enters with
// eta = 1 / ior where n . d_in < 0, else leaves with eta = ior; TIR is no path.
std::optional<PairHit> trace_pair(const SpecularTriangle& t1, const SpecularTriangle& t2,
                                  Real u1, Real v1, const PairOracleSetup& setup);

// E = cos(theta1) / r^2 * dA1 / dA3 at the receiver hit of (u1, v1), unit intensity:
// cos(theta1) = |g1^ . d0|, dA1 = |g1| du dv, dA3 = |dx3/du x dx3/dv| du dv by central
// differences at h and h / 2, Richardson-combined. Unreliable where the stencil meets an
// undefined point or a side switch, dA3 is 0 or the estimates spread by > 1 %.
IrradianceEstimate pair_irradiance_fd(const SpecularTriangle& t1, const SpecularTriangle& t2,
                                      Real u1, Real v1, const PairOracleSetup& setup,
                                      Real step = 1e-5);

}  // namespace caustics::testing
