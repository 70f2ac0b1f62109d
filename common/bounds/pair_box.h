// SPDX-License-Identifier: Apache-2.0
// One quadtree step of the two-bounce bounder: position bound, validity signs,
// irradiance bound and injectivity certificate of one box of T1's (u1, v1) for one pass
// (orientation of each T vertex fixed), by interval arithmetic in mean-value (centred)
// form over the composite map of pair_map.h (docs/BOUNDS.md "Two-bounce chains").
#pragma once

#include "common/bounds/bound_params.h"
#include "common/bounds/box_analysis.h"
#include "common/bounds/pair_map.h"
#include "common/math/interval.h"
#include "common/math/taylor1.h"

namespace caustics::bounds::pair_detail {

// Per-pair constants of E = h x_u / (r^3 |det J|) (ALGORITHM-two-bounce §2.1): h = the
// light's distance to T1's plane, x_u = |E11 x E12| / |eu x ev|; both rounded up.
struct PairConstants {
    double plane_distance = 0.0;  // h
    double area_ratio = 0.0;      // x_u
};

// Barycentric slack of the "(u2, v2) inside T2" discard: points this far outside the
// closed triangle are still kept (the path solver accepts roots within 1e-10).
inline constexpr double k_inside_slack = 1e-9;

struct PairBoxVerdict {
    BoxAction action = BoxAction::discard;
    BoxFlags flags;
    math::Interval u3{0.0, 1.0};  // leaf: receiver position bound (unclipped)
    math::Interval v3{0.0, 1.0};
    double value = 0.0;      // leaf: upper bound of E (unit intensity) or k_unbounded
    double value_min = 0.0;  // lower bound of E where admissible (drives alpha)
    bool certified = false;  // map injective on the box (Gale-Nikaido)
    // Enclosure of d(u3, v3) / d(u1, v1) on the whole box (every box, discarded ones
    // too), valid only if jacobian_whole_box (else it covers admissible points only).
    math::Taylor1 jacobian[2][2];
    bool jacobian_whole_box = true;
};

// Injectivity certificates of the map F = (u3, v3) on a region of (u1, v1), from a
// fixed matrix J0 (a Jacobian near the region's centre; any J0 is valid):
//  * rectangle (Gale-Nikaido, Math. Annalen 159, 1965; as box_analysis.h
//    certify_injective): with M = J0^T, M J is a P-matrix, i.e. c0 . J e0 > 0,
//    c1 . J e1 > 0 (c_k the columns of J0) and det J has the sign of det J0, everywhere
//    on a closed rectangle => F injective on it (M F is, M being invertible);
//  * convex: with M = sign(det J0) adj(J0) (a positive multiple of J0^-1), the
//    symmetric part of M J positive definite everywhere on a convex set D => F
//    injective on D ((x - y)^T M (F(x) - F(y)) = integral of (x - y)^T M J (x - y) > 0).
//    Used with D = (rectangle) n (T1's triangle u1, v1 >= 0, u1 + v1 <= 1), so boxes
//    beyond the triangle need not pass.
// Both conditions may be checked piecewise, with the same J0, on the boxes of a
// partition (of the rectangle, resp. of boxes covering D).
struct InjectivityTest {
    double m[2][2] = {};  // J0
    int det_sign = 0;     // sign of det J0 (0: unusable)
};
InjectivityTest injectivity_test_of(const math::Taylor1 j[2][2]);
// The test with J0 = the exact Jacobian at the box's centre (double forward-mode
// derivatives), for boxes whose enclosure is unbounded.
InjectivityTest injectivity_test_at_centre(const PairSetup& setup, const Box& box);
// True if the rectangle (Gale-Nikaido) condition holds on the whole box whose Jacobian
// enclosure is j.
bool passes_rectangle(const InjectivityTest& test, const math::Taylor1 j[2][2]);
// True if the convex-set condition holds on the whole box whose Jacobian enclosure is j.
bool passes_convex(const InjectivityTest& test, const math::Taylor1 j[2][2]);

// The enclosure of d(u3, v3) / d(u1, v1) on `box` alone (certificate refinement);
// false when it does not cover the whole box (PairValues::clamped).
bool jacobian_on_box(const PairSetup& setup, const Box& box, math::Taylor1 out[2][2]);

// Decides what to do with `box` in the pass described by `setup`. `try_certify`: test
// injectivity of the box on its own (skipped when an ancestor is certified).
PairBoxVerdict analyze_pair_box(const PairSetup& setup, const Box& box,
                                const PairConstants& constants, const BoundParams& params,
                                bool try_certify);

}  // namespace caustics::bounds::pair_detail
