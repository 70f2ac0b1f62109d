// SPDX-License-Identifier: Apache-2.0
// The composite forward map of a two-vertex specular chain (ALGORITHM-two-bounce §1, §2.1):
// light -> x1(u1, v1) on T1 -> x2 = hit of T2's plane, (u2, v2) -> hit of the receiver
// plane, (u3, v3); R or T at each vertex. Point evaluation with first derivatives and the
// path irradiance; the outward-rounded interval image of a (u1, v1) box for exclusion.
#pragma once

#include <array>
#include <cstddef>

#include "common/bounds/chain_polynomials.h"
#include "common/geometry/receiver.h"
#include "common/geometry/vec.h"
#include "common/math/interval.h"
#include "common/solve/specular_solve.h"

namespace caustics::solve {

// One specular vertex of a chain: its triangle (edge form, bounds::specular_triangle_of),
// the event there and, for T, the object's index of refraction (air outside).
struct ChainVertex {
    bounds::SpecularTriangle tri;
    Event event = Event::reflection;
    double ior = 1.5;
};

// Which way light crosses each T vertex (ignored at an R vertex): entering = the incident
// ray comes from the shading-normal side (eta = 1 / ior), else leaving (eta = ior). On a
// fixed branch the map is smooth wherever defined; a point's branch follows its signs.
struct TwoVertexBranch {
    bool entering1 = true, entering2 = true;
    friend bool operator==(const TwoVertexBranch&, const TwoVertexBranch&) = default;
};

// The branches a chain has: 1 (RR), 2 (RT, TR) or 4 (TT); entries [0, count).
struct TwoVertexBranches {
    std::array<TwoVertexBranch, 4> items{};
    std::size_t count = 0;
};
TwoVertexBranches two_vertex_branches(const ChainVertex& first, const ChainVertex& second);

// Point evaluation of the map at (u1, v1), derivatives by forward-mode dual numbers.
// Admissible (CONTRACT.md "Admissible vertex", the rules solve_paths applies per vertex,
// with the incident ray d_in and shading normal n of each vertex, g its face normal):
//   R: n . d_in < 0 and (g . (-d_in)) (g . n) > 0 (front side, geometric side consistent);
//   T: n . d_in < 0 enters (eta = 1 / ior) else leaves (eta = ior); TIR = undefined;
//   tau1 > 0 (x2 ahead of x1), tau2 > 0 (receiver plane ahead of x2), (u1, v1) in T1 and
//   (u2, v2) in T2 (closed), d2 . (edge_u x edge_v) < 0 unless receiver_two_sided.
// (u3, v3) in [0, 1]^2 is reported separately (on_receiver).
struct TwoVertexPoint {
    // Every step defined: no TIR, zero normal, light at x1, ray parallel to a plane;
    // never for a degenerate T1, T2 (geometry::Triangle::is_degenerate) or receiver.
    bool defined = false;
    bool admissible = false;   // defined, sides_ok, inside T1 and T2 (closed)
    bool sides_ok = false;     // the side, tau and receiver-side rules above (not insideness)
    bool on_receiver = false;  // u3, v3 in [0, 1]
    double u1 = 0, v1 = 0, u2 = 0, v2 = 0, u3 = 0, v3 = 0;
    double du3[2] = {}, dv3[2] = {};  // d(u3)/d(u1), d(u3)/d(v1); same for v3
    double det = 0;                   // det d(u3, v3)/d(u1, v1)
    double tau1 = 0, tau2 = 0;        // |x2 - x1|, |x3 - x2| along d1, d2 (signed)
    double r = 0;                     // |x1 - light|
    Vec3 x1{0.0}, x2{0.0}, x3{0.0}, d0{0.0}, d1{0.0}, d2{0.0};  // d* unit
    Vec3 n1{0.0}, n2{0.0};  // unit shading normals as interpolated (not flipped)
    bool entering1 = true, entering2 = true;  // T vertices only (true at R)
    double eta1 = 1.0, eta2 = 1.0;            // relative index used (1 at R)
    // E = cos(theta1) / r^2 * dA1 / dA3 = h x_u / (r^3 |det J|), x_u = |g1| / |edge_u x
    // edge_v| (ALGORITHM-two-bounce §2.1): unit intensity, no Fresnel, on the receiver
    // plane; +inf on a fold (det = 0); 0 where not defined.
    double irradiance = 0;
};

TwoVertexPoint evaluate_two_vertex(const ChainVertex& first, const ChainVertex& second,
                                   const Vec3& light, const geometry::Receiver& receiver,
                                   double u1, double v1, bool receiver_two_sided = false);

// The map on ONE branch at (u1, v1) (no branch choice from the signs: the smooth
// extension the solver's Newton iteration uses). `defined` as above; side flags of the
// point are filled but `admissible` also requires the point's own branch to be `branch`.
TwoVertexPoint evaluate_two_vertex_on(const ChainVertex& first, const ChainVertex& second,
                                      const Vec3& light, const geometry::Receiver& receiver,
                                      double u1, double v1, TwoVertexBranch branch,
                                      bool receiver_two_sided = false);

// Interval image of the box [u0, u0 + du] x [v0, v0 + dv] of (u1, v1) on one branch:
// every field encloses (outward rounded) the value of its quantity at every point of the
// box where the branch's map is defined and TIR-free (entire() where it cannot be
// bounded, e.g. a denominator straddling 0); the natural interval extension of the
// homogeneous chain (§1), intersected with the mean value form where the derivative
// enclosures are finite. Sign quantities (> 0 at every admissible point of the branch,
// rules of evaluate_two_vertex; directions d0, d1, d2 enter as positive multiples of the
// unit ones, so only the signs of light1, tau1, in2, tau2, facing are meaningful):
//   light1  n1 . (light - x1)  times +1 (R, T entering) or -1 (T leaving)
//   geo1    (g1 . (light - x1)) (g1 . n1)                       (R only, else [1, 1])
//   tau1    x2 = x1 + tau1 d1
//   in2     -(n2 . d1) times +1 (R, T entering) or -1 (T leaving)
//   geo2    -(g2 . d1) (g2 . n2)                                  (R only, else [1, 1])
//   tau2    x3 = x2 + tau2 d2
//   facing  -(d2 . (edge_u x edge_v))                 (only if the receiver is one-sided)
// Insideness (>= 0 at admissible points): u1 box itself, u2, v2, w2 = 1 - u2 - v2.
// k1, k2: cos^2 of the transmitted angle (>= 0 without TIR; [1, 1] at R).
// empty = proven: no point of the box is admissible on this branch (a sign is surely
// violated, TIR everywhere, (u2, v2) surely outside T2, the box outside T1's closed
// triangle, or a degenerate T1, T2 or receiver); the other fields are then
// not meaningful. (u3, v3) in [0, 1]^2 is NOT part of `empty` (targets may be outside).
struct TwoVertexBoxImage {
    bool empty = false;
    // The map is undefined at every point of the box (TIR everywhere, degenerate
    // geometry): empty is set and no other field is an enclosure of anything.
    bool undefined = false;
    math::Interval u2, v2, w2, u3, v3;
    math::Interval du2[2], dv2[2], du3[2], dv3[2];  // d/d(u1), d/d(v1)
    math::Interval det;                             // det d(u3, v3)/d(u1, v1)
    math::Interval light1, geo1, tau1, in2, geo2, tau2, facing, k1, k2;
    // Homogeneous (Cramer) form of the two plane hits, valid also where a denominator
    // straddles 0: u2 = u2_hat / kappa2, v2 = v2_hat / kappa2, w2 = w2_hat / kappa2,
    // tau1 = tau1_hat / kappa2; u3 = u3_hat / kappa3, v3 = v3_hat / kappa3, tau2 = tau2_hat
    // / kappa3 (tau1, tau2 up to a positive factor). `empty` uses them (an admissible
    // point has u2_hat, v2_hat, w2_hat >= 0 and tau1_hat > 0 times sign(kappa2) ...);
    // a target (u3*, v3*) is missed when u3_hat - u3* kappa3 or v3_hat - v3* kappa3
    // excludes 0.
    math::Interval kappa2, u2_hat, v2_hat, w2_hat, tau1_hat;
    math::Interval kappa3, u3_hat, v3_hat, tau2_hat;
    // evaluate_two_vertex_box only: the midpoint (u_mid, v_mid) of the box and the
    // enclosures of u3, v3 there (entire() where the map is undefined at it).
    double u_mid = 0.0, v_mid = 0.0;
    math::Interval u3_mid = math::Interval::entire(), v3_mid = math::Interval::entire();
};

TwoVertexBoxImage evaluate_two_vertex_box(const ChainVertex& first, const ChainVertex& second,
                                          const Vec3& light, const geometry::Receiver& receiver,
                                          const bounds::Box& box, TwoVertexBranch branch,
                                          bool receiver_two_sided = false);

// The same image computed without derivatives (cheaper; du*, dv*, det are entire()).
TwoVertexBoxImage evaluate_two_vertex_box_values(const ChainVertex& first,
                                                 const ChainVertex& second, const Vec3& light,
                                                 const geometry::Receiver& receiver,
                                                 const bounds::Box& box, TwoVertexBranch branch,
                                                 bool receiver_two_sided = false);

}  // namespace caustics::solve
