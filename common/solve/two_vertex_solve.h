// SPDX-License-Identifier: Apache-2.0
// Exact two-vertex specular paths light -> T1 -> T2 -> receiver point (issue 12,
// ALGORITHM-two-bounce §6 with the single-bounce solver's design, specular_solve.h):
// all solutions of (u3, v3)(u1, v1) = target by interval exclusion + Krawczyk isolation +
// Newton over T1's (u1, v1) square, per branch, and their irradiance.
#pragma once

#include <cstddef>
#include <vector>

#include "common/geometry/receiver.h"
#include "common/geometry/vec.h"
#include "common/solve/specular_solve.h"
#include "common/solve/two_vertex_map.h"

namespace caustics::solve {

struct TwoVertexSolveOptions {
    // fast: per branch, the value image of the whole square first (most pairs of a
    // lookup are excluded there), then the search of its quarters; rigorous: the search
    // of the square from its derivative image (the reference fast is tested against).
    SolveMethod method = SolveMethod::fast;
    bool receiver_two_sided = false;  // else paths must arrive on the receiver's front
    // Boxes of side <= min_box_size neither excluded nor isolated become Newton starts.
    double min_box_size = 1.0 / 512.0;
    // Cap on boxes examined per branch; past it the open boxes become leaves and
    // stats.work_exceeded is set (solutions may then be missed).
    std::size_t max_boxes = 20000;
    int max_newton_iterations = 40;
    // Accepted roots may lie this far outside T1 and T2 (barycentric units).
    double inside_slack = 1e-10;
    // The forward trace must land within trace_tolerance * (tau1 + tau2) of the target.
    double trace_tolerance = 1e-9;
    // Roots closer than this in (u1, v1) (max norm) are one solution.
    double dedup_distance = 1e-8;
};

// One admissible path light -> x1 -> x2 -> x3 (the target point).
struct TwoVertexPath {
    double u1 = 0, v1 = 0, u2 = 0, v2 = 0;  // barycentrics on T1, T2
    Vec3 x1{0.0}, x2{0.0}, x3{0.0};
    Vec3 d0{0.0}, d1{0.0}, d2{0.0};  // unit: light -> x1, x1 -> x2, x2 -> x3
    Vec3 n1{0.0}, n2{0.0};           // unit shading normals as interpolated (not flipped)
    bool entering1 = true, entering2 = true;  // T vertices (true at R)
    double eta1 = 1.0, eta2 = 1.0;            // relative index used (1 at R)
    // E = h x_u / (r^3 |det d(u3, v3)/d(u1, v1)|): unit intensity, no Fresnel, on the
    // receiver plane (TwoVertexPoint::irradiance); +inf on a fold.
    double irradiance = 0;
    bool isolated = false;  // a Krawczyk test proved it its box's only root
};

struct TwoVertexSolveStats {
    std::size_t branches = 0;         // branches examined (RR 1, RT / TR 2, TT 4)
    std::size_t square_excluded = 0;  // branches whose whole square the image excluded
    std::size_t searched = 0;         // branches that ran the box search
    std::size_t boxes = 0, excluded = 0, isolated = 0, leaves = 0;
    std::size_t newton_starts = 0;
    std::size_t rejected = 0;  // converged roots failing the forward-trace acceptance
    bool work_exceeded = false;
};

struct TwoVertexSolveResult {
    std::vector<TwoVertexPath> paths;
    TwoVertexSolveStats stats;
};

// Returns every admissible path of the ordered pair (first = T1 on the light side,
// second = T2 on the receiver side) from the point light to receiver.point(u3, v3), with
// admissibility as evaluate_two_vertex (CONTRACT.md "Admissible vertex" per vertex, tau1,
// tau2 > 0, x1 in T1 and x2 in T2 within inside_slack, receiver front side unless
// receiver_two_sided). Degenerate T1, T2 or receiver, and T1 == T2 (the same triangle):
// no path. Visibility and Fresnel are the caller's.
// Guarantee (as solve_paths_with_stats): per branch (TwoVertexBranch, on which the map
// is smooth where defined), boxes of (u1, v1) are discarded only by outward-rounded
// interval arithmetic (evaluate_two_vertex_box: a side sign, tau or T2-insideness
// surely violated, TIR everywhere, or the u3 / v3 enclosure missing the target), or by
// the Krawczyk test with a finite interval Jacobian (finite only where the whole box is
// defined: any undefined point makes a derivative enclosure unbounded), so no root is
// lost there. A root can be missed only in an unresolved leaf (side <= min_box_size)
// whose Newton start does not converge to it without leaving the leaf's neighbourhood
// (8 box sides; near a fold, det J ~ 0, two roots in one leaf, near a TIR or kappa2 = 0
// boundary), or when max_boxes is exceeded (stats.work_exceeded). Final acceptance is
// the double-precision forward trace (evaluate_two_vertex).
TwoVertexSolveResult solve_two_vertex_paths(const ChainVertex& first, const ChainVertex& second,
                                            const Vec3& light,
                                            const geometry::Receiver& receiver, double u3,
                                            double v3,
                                            const TwoVertexSolveOptions& options = {});

}  // namespace caustics::solve
