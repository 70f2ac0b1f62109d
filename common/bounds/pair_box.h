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
    // Enclosure of d(u3, v3) / d(u1, v1) on the box (every box, discarded ones too).
    math::Taylor1 jacobian[2][2];
};

// The Gale-Nikaido test (Math. Annalen 159, 1965; as box_analysis.h certify_injective):
// a C^1 map whose Jacobian J is a P-matrix on a whole closed rectangle is injective
// there; M F with a constant invertible M is injective iff F is. With M = J0^T
// (J0 = m, any fixed matrix, here a box centre's Jacobian), M J is a P-matrix iff
// c0 . J e0 > 0, c1 . J e1 > 0 (c_k the columns of J0) and det J has the sign of det J0.
// The condition may be checked piecewise: it holds on a rectangle iff it holds on each
// piece of a partition of it, with the same M.
struct InjectivityTest {
    double m[2][2] = {};
    int det_sign = 0;  // sign of det m (0: unusable)
};
InjectivityTest injectivity_test_of(const math::Taylor1 j[2][2]);
// True if the condition holds on the whole box whose Jacobian enclosure is j.
bool passes(const InjectivityTest& test, const math::Taylor1 j[2][2]);

// Decides what to do with `box` in the pass described by `setup`. `try_certify`: test
// injectivity (skipped when an ancestor is certified).
PairBoxVerdict analyze_pair_box(const PairSetup& setup, const Box& box,
                                const PairConstants& constants, const BoundParams& params,
                                bool try_certify);

}  // namespace caustics::bounds::pair_detail
