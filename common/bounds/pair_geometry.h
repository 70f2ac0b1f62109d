// SPDX-License-Identifier: Apache-2.0
// The geometric exclusion tests behind candidate_pairs (pair_candidates.h): side ranges
// by Bernstein bounds, direction cones and the generalized half-vector test, interval
// boxes of the outgoing direction at vertex 1 and the line/ray-versus-box test. Every
// test answers "excluded" only when no admissible configuration exists (with margins for
// rounding); otherwise "possible".
#pragma once

#include <array>
#include <span>

#include "common/bounds/chain_polynomials.h"
#include "common/geometry/vec.h"
#include "common/math/interval.h"

namespace caustics::bounds::pair_detail {

// A triangle's corners and corner normals, enlarged by a relative k_enlarge about the
// centroid (normals extrapolated alike: both are affine in (u, v)), so that roots a
// solver accepts within its edge slack stay covered; plus its bounding box.
inline constexpr double k_enlarge = 1e-6;
struct Corners {
    std::array<Vec3, 3> p{}, n{};
    Vec3 lo{0.0}, hi{0.0};
};
Corners corners_of(const SpecularTriangle& tri);
// The 4 midpoint sub-triangles (positions and normals at the barycentric midpoints).
std::array<Corners, 4> split(const Corners& c);
// Returns the corners of a parallelogram piece of the receiver: origin + [u0, u0 + du] x
// [v0, v0 + dv] in (u, v).
std::array<Vec3, 4> receiver_piece(const Vec3& origin, const Vec3& edge_u, const Vec3& edge_v,
                                   double u0, double v0, double du, double dv);

// An enclosure [lo, hi] (margins included) of n(u, v) . (q - x(u, v)) over the triangle
// and q in the convex hull of `points`: the min / max of its quadratic Bernstein
// coefficients on the triangle (n, x affine: b_ii = N_i . (q - P_i), b_ij = (N_i . (q -
// P_j) + N_j . (q - P_i)) / 2), which is linear in q, so the hull's corners suffice.
struct Range {
    double lo = 0.0, hi = 0.0;
};
Range facing_range(const Corners& t, std::span<const Vec3> points);

// The rule at one vertex: reflection (front side only), or refraction with the ior of
// the triangle's object (entering eta = 1 / ior, leaving eta = ior).
struct VertexRule {
    bool reflect = true;
    double ior = 1.5;
};

// True when the side ranges rule the vertex out: prev = range of n . (previous vertex -
// x), next = range of n . (next vertex - x). R: both must be able to be > 0; T: one > 0
// and the other < 0 (entering or leaving).
bool sides_excluded(const VertexRule& rule, const Range& prev, const Range& next);

// A circular cone of directions (axis unit, half-angle < pi/2) holding every non-negative
// combination of the vectors it was built from; invalid when a vector is (relatively)
// too short to have a reliable direction or the half-angle reaches pi/2.
struct Cone {
    Vec3 axis{0.0};
    double half = 0.0;
    bool valid = false;
};
// `scale`: magnitude of the coordinates the vectors were computed from (differences of
// points): a vector shorter than 1e-6 scale makes the cone invalid (its direction error
// could exceed the 1e-9 rad margin).
Cone cone_of(std::span<const Vec3> vectors, double scale);

// True when no w_prev in `prev`, w_next in `next` (directions from the vertex towards the
// previous / next vertex) and normal in `normal` satisfy the vertex law with the side
// rules: R: n . w_prev > 0, n . w_next > 0, h = w_prev + w_next || +n; T entering:
// n . w_prev > 0 > n . w_next, h = w_prev + ior w_next; T leaving: n . w_prev < 0 <
// n . w_next, h = ior w_prev + w_next; T: h || -n for ior > 1, +n for ior < 1 (§4.3:
// h || -n_inc into a denser medium, +n_inc into a less dense one). Invalid cones make
// the affected test "possible".
bool vertex_excluded(const VertexRule& rule, const Cone& prev, const Cone& next,
                     const Cone& normal);

// Interval box (outward rounded) of the unit outgoing direction d1 at vertex 1 over all
// points and normals of `piece` (x in its box, n in the box of its corner normals), for
// light at `light`: R d1 = d - 2 (n^ . d) n^ with n^ . d <= 0 (front side); T the union
// of the entering and leaving branches t = eta d + (eta c - sqrt(k)) m, k = 1 - eta^2 (1
// - c^2) clamped to k >= 0 (k < 0 is total internal reflection: no ray). `empty` when no
// branch exists; the whole [-1, 1]^3 when a normalization is undefined.
struct DirectionBox {
    math::Interval c[3];
    bool empty = false;
};
DirectionBox outgoing_box(const Corners& piece, const Vec3& light, const VertexRule& rule);

// True when some ray x1 + tau d, tau > 0, x1 in [x_lo, x_hi], d in `d`, may meet the box
// [b_lo, b_hi]: with W = B - X, 0 in W x D (line) and W . D > 0 possible (ray).
bool ray_may_meet(const Vec3& x_lo, const Vec3& x_hi, const DirectionBox& d, const Vec3& b_lo,
                  const Vec3& b_hi);

}  // namespace caustics::bounds::pair_detail
