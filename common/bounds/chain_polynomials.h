// SPDX-License-Identifier: Apache-2.0
// Rational formulations of the one-bounce chains R and T on a barycentric box
// (ALGORITHM-precompute §1.2, §2, §3): receiver coordinates, validity signs and the
// pieces of the irradiance (generalized geometric term) as polynomials.
#pragma once

#include "common/geometry/mesh.h"
#include "common/geometry/receiver.h"
#include "common/geometry/vec.h"
#include "common/math/polynomial.h"

namespace caustics::bounds {

// A specular triangle in edge form with linearly interpolated, unnormalized shading
// normals: x1(u, v) = p0 + u e1 + v e2, n1(u, v) = n0 + u dn1 + v dn2 (§1.1).
struct SpecularTriangle {
    Vec3 p0{0.0}, e1{0.0}, e2{0.0};
    Vec3 n0{0.0}, dn1{0.0}, dn2{0.0};
};

// Returns triangle t of `mesh` in edge form (world space, the mesh's unit corner normals):
// the one construction the bounder and the renderer's solver share, so both see the
// same surface.
SpecularTriangle specular_triangle_of(const geometry::Mesh& mesh, std::size_t t);

// A square or rectangular box [u0, u0 + du] x [v0, v0 + dv] of barycentric coordinates.
struct Box {
    double u0 = 0.0, v0 = 0.0, du = 1.0, dv = 1.0;
};

// Which way light crosses a refracting triangle. `entering`: light on the shading-normal
// side, eta = 1 / ior; `exiting`: light on the other side, eta = ior (total internal
// reflection possible). Each is bounded separately; admissible paths of the two never
// coincide, and a tuple's bound is the sum of both.
enum class RefractionSide { entering, exiting };

// Polynomials of one box in local coordinates (s, t) in [0, 1]^2 (u = u0 + s du,
// v = v0 + t dv), plus remainder variables for T. All share one variable count.
struct BoxPolynomials {
    int num_vars = 2;
    int s_var = 0, t_var = 1;  // local box coordinates
    // Position stage: u2 = u_num / denom, v2 = v_num / denom (Cramer's rule, §2).
    math::Polynomial u_num, v_num, denom;
    // Each is > 0 at every admissible point: light on the front side of the shading
    // normal, the receiver ahead of the ray (tau > 0), and for R the geometric-side
    // consistency of §2 (s0, s1, s2).
    math::Polynomial validity[3];
    int validity_count = 0;
    // Irradiance stage: the same map, in a representation whose first derivatives in
    // (s, t) are exact at some point of the remainder box (§3.2); identical to the
    // position polynomials for R. irradiance_available is false when the square root's
    // argument may reach 0 on the box (no derivative envelope exists there).
    bool irradiance_available = true;
    math::Polynomial irr_u_num, irr_v_num, irr_denom;
    // |x1 - pL|^2.
    math::Polynomial light_distance2;
    // True when no point of the box can be admissible (e.g. total internal reflection
    // everywhere); the other fields are then unspecified.
    bool inadmissible = false;
};

// Builds the single-reflection polynomials (exact, §2) for `box`.
BoxPolynomials reflection_polynomials(const SpecularTriangle& tri, const Box& box,
                                      const Vec3& light, const geometry::Receiver& receiver);

// Builds the single-refraction polynomials for `box` with remainder variables
// (variables: 0 = x, 1 = y, 2 = s, 3 = t). Position: envelope A on sqrt(beta) with the
// remainder y (§3.1); irradiance: envelope B with x, y (§3.2). `ior` is the object's
// index of refraction (outside medium: 1).
BoxPolynomials refraction_polynomials(const SpecularTriangle& tri, const Box& box,
                                      const Vec3& light, const geometry::Receiver& receiver,
                                      double ior, RefractionSide side);

}  // namespace caustics::bounds
