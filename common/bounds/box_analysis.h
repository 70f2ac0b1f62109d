// SPDX-License-Identifier: Apache-2.0
// One quadtree step (ALGORITHM-precompute §6.2, with the reference's defects fixed):
// position bound, validity signs, irradiance bound and an injectivity certificate.
#pragma once

#include "common/bounds/bound_params.h"
#include "common/bounds/chain_polynomials.h"
#include "common/math/interval.h"

namespace caustics::bounds {

// Per-triangle constants of the irradiance E = h x_u / (r^3 |det J|) (§4.1): h = distance
// from the light to the triangle's plane, x_u = |e1 x e2| / |eu x ev| (barycentric to
// receiver-parameter area). Both are rounded up.
struct TriangleConstants {
    double plane_distance = 0.0;  // h
    double area_ratio = 0.0;      // x_u
};

enum class BoxAction { discard, split, leaf };

// Why a box was split or how a leaf was bounded (for --stats).
struct BoxFlags {
    bool position_unresolved = false;  // receiver denominator may vanish
    bool sign_ambiguous = false;       // a validity sign changes inside
    bool irradiance_unbounded = false; // no finite irradiance bound
    bool certified = false;            // injectivity certified on this box
};

struct BoxVerdict {
    BoxAction action = BoxAction::discard;
    BoxFlags flags;
    math::Interval u2{0.0, 1.0};  // leaf: position bound on the receiver (unclipped)
    math::Interval v2{0.0, 1.0};
    double value = 0.0;      // leaf: upper bound of E for unit intensity (or k_unbounded)
    double value_min = 0.0;  // lower bound of E where admissible (drives alpha)
};

// Decides what to do with `box`. `try_certify`: test injectivity of the map
// (s, t) -> (u2, v2) on the box (skipped when an ancestor is already certified).
BoxVerdict analyze_box(const BoxPolynomials& polys, const Box& box,
                       const TriangleConstants& constants, const BoundParams& params,
                       bool try_certify);

// Returns true if the map F: (s, t) -> (u2, v2) with Jacobian J = N / q^2 (q^2 > 0) is
// certified injective on the box, by the Gale-Nikaido theorem (Math. Annalen 159, 1965):
// a map whose Jacobian is a P-matrix everywhere on a closed rectangle is injective there.
// With the constant M = J0^T (rows: the columns c0, c1 of J0 ~ `centre`), M J is a
// P-matrix iff c0 . J e0 > 0, c1 . J e1 > 0 and det M det J > 0 on the box: each column
// of J stays within 90 degrees of its centre direction and det J keeps the sign
// `det_sign` of det J0. Strongly anisotropic maps (caustics) pass, unlike tests based on
// ||J0^-1 J - I|| < 1. The first two are checked with Bernstein ranges (polynomials,
// correlations kept); det_sign (+1 or -1) must come from a certified one-signed det J.
// For T the remainder variables range over their box too, covering the true Jacobian.
bool certify_injective(const math::Polynomial jacobian_numerator[2][2],
                       const double centre[2][2], int det_sign);

}  // namespace caustics::bounds
