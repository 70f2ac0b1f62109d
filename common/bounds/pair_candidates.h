// SPDX-License-Identifier: Apache-2.0
// Candidate ordered triangle pairs (t1 at vertex 1 = light side, t2 at vertex 2) of a
// two-bounce chain RR, RT, TR or TT, pruned soundly (ALGORITHM-two-bounce §4, with the
// defects of §4.5 and §7 #5, #7, #8 fixed): a pair is dropped only when no admissible
// path light -> x1 in t1 -> x2 in t2 -> receiver quad can exist.
//
// Admissibility assumed (the weakest form of CONTRACT "Admissible vertex", so that every
// stricter rule a solver or light tracer adds keeps the pruning sound): R needs the
// previous vertex on the front side of the interpolated shading normal n (then the next
// one is too); T needs the previous and the next vertex on opposite sides of n, entering
// (previous vertex on n's side, eta = 1 / ior) or leaving (eta = ior); any ior > 0 per
// triangle. Geometric-normal consistency and visibility are NOT used (a solver may add
// them); the receiver's facing side only with PairOptions::receiver_two_sided = false. Self pairs (the same triangle at both vertices: equal
// p0, e1, e2) are skipped: x2 - x1 then lies in one plane, a measure-zero set of paths
// (§4.5, §7 #8). Degenerate triangles (zero area: no flux) and triangles with a
// non-finite corner or normal are skipped. Every triangle is enlarged by a relative 1e-6
// about its centroid first (roots a solver accepts within its edge slack stay covered).
//
// Stages, cheapest first; a pair counted at stage k passed every test before it:
//   all          |first| x |second|
//   distinct     minus self pairs
//   facing       per triangle: t1, t2 usable; R at t1: the light can be on the front
//                side somewhere on t1; T at t1: the refracted direction exists somewhere
//                (not total internal reflection everywhere); R at t2: some receiver
//                point can be in front of t2 (Bernstein bounds of the quadratic
//                n(u, v) . (q - x(u, v)) over the triangle, q over the receiver quad);
//                one-sided receiver: some point of t2 in front of the receiver plane
//   direction    BVH over vertex-2 triangles: the line x1 + tau d1, tau > 0, can meet
//                t2's box, with d1 the interval box (outward rounded, plain interval
//                sqrt) of the outgoing unit direction over 4^direction_depth pieces of t1
//                (§4.2, generalized to R, T entering/leaving, any ior)
//   sides        per pair: the side rules above at both vertices with x2 over t2 and
//                x1 over t1 (Bernstein bounds, as for `facing`)
//   half_vector  generalized half-vector test at both vertices (§4.3 rules: R h || +n_inc,
//                T into a denser medium h || -n_inc, into a less dense one h || +n_inc,
//                h = eta_prev w_prev + eta_next w_next), with direction cones of the
//                whole triangles (rotation invariant, no frames); the receiver quad is
//                split (up to 4^receiver_depth pieces) where its cone is too wide
//   domain       the same test on sub-triangles of t1 (up to 4^domain_depth, §4.4 with
//                the pieces kept separate, §7 #22), each paired with sub-triangles of t2
//                (up to 4^second_domain_depth): the pair survives if one piece pair does
// The result is sorted by (first, second). Work is parallel over t1 (all cores by
// default); memory is O(|first| + |second| + result): pairs are never materialized.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "common/bounds/chain_polynomials.h"
#include "common/geometry/receiver.h"
#include "common/geometry/vec.h"
#include "common/scene/effects.h"

namespace caustics::bounds {

// Number of pairs left after each stage (see above); for `--stats`.
struct PairStageCounts {
    std::uint64_t all = 0;
    std::uint64_t distinct = 0;
    std::uint64_t facing = 0;
    std::uint64_t direction = 0;
    std::uint64_t sides = 0;
    std::uint64_t half_vector = 0;
    std::uint64_t domain = 0;  // = the number of candidates returned

    PairStageCounts& operator+=(const PairStageCounts& o);
};

// Returns "all A, distinct B, facing C, direction D, sides E, half_vector F, domain G"
// (one line for `--stats`).
std::string describe(const PairStageCounts& counts);

// Indices into the first-side and second-side triangle lists.
struct TrianglePair {
    std::uint32_t first = 0, second = 0;
    friend bool operator==(const TrianglePair&, const TrianglePair&) = default;
    friend auto operator<=>(const TrianglePair&, const TrianglePair&) = default;
};

struct PairOptions {
    int threads = 0;              // 0: all cores
    int direction_depth = 1;      // t1 split into 4^depth pieces for the d1 boxes (0..3)
    int receiver_depth = 3;       // receiver split up to 4^depth for the half-vector test
    int domain_depth = 2;         // 0: no domain stage (domain = half_vector)
    int second_domain_depth = 1;  // then t2 split into up to 4^depth pieces (0: not split)
    // false: the receiver is one-sided (light must arrive from the side of edge_u x
    // edge_v), so a t2 wholly behind the receiver plane is dropped at `facing`.
    bool receiver_two_sided = true;
    // Called with (t1 done, total) from worker threads (concurrently; thread-safe).
    std::function<void(std::size_t done, std::size_t total)> on_progress;
};

// Returns the candidate ordered pairs of `chain` (RR, RT, TR or TT; R and T give an empty
// list and zero counts). first_side / second_side: the triangles allowed at vertex 1 /
// vertex 2 (may be the same list, e.g. one closed glass mesh, or different objects);
// first_ior / second_ior: the index of refraction per triangle where that vertex is T
// (same length as the list), ignored (may be empty) where it is R. `counts` (may be
// null) receives the stage counts.
std::vector<TrianglePair> candidate_pairs(scene::Chain chain,
                                          std::span<const SpecularTriangle> first_side,
                                          std::span<const double> first_ior,
                                          std::span<const SpecularTriangle> second_side,
                                          std::span<const double> second_ior, const Vec3& light,
                                          const geometry::Receiver& receiver,
                                          PairStageCounts* counts);

// The same with explicit options.
std::vector<TrianglePair> candidate_pairs(scene::Chain chain,
                                          std::span<const SpecularTriangle> first_side,
                                          std::span<const double> first_ior,
                                          std::span<const SpecularTriangle> second_side,
                                          std::span<const double> second_ior, const Vec3& light,
                                          const geometry::Receiver& receiver,
                                          const PairOptions& options, PairStageCounts* counts);

}  // namespace caustics::bounds
