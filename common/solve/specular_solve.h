// SPDX-License-Identifier: Apache-2.0
// Exact one-bounce specular paths light -> triangle -> point (ALGORITHM-render §5):
// all solutions by interval exclusion + Krawczyk isolation + Newton (after two cheap
// proofs, SolveMethod::fast), and their generalized geometric term (irradiance per unit
// intensity, §6).
#pragma once

#include <cstddef>
#include <vector>

#include "common/bounds/chain_polynomials.h"
#include "common/geometry/vec.h"

namespace caustics::solve {

// The single specular event: reflection (R) or refraction (T).
enum class Event { reflection, refraction };

// How solve_paths_with_stats searches a triangle (both return every admissible path,
// under the guarantee stated there):
//   fast       direction-cone exclusion of the whole triangle, else Newton from its
//              centroid with a uniqueness certificate (interval Jacobian regular on
//              [0, 1]^2), else the rigorous search;
//   rigorous   the interval search of the whole unit square alone (the reference the
//              fast path is tested against).
enum class SolveMethod { fast, rigorous };

struct SolveOptions {
    SolveMethod method = SolveMethod::fast;
    // Normal of the receiver plane through x2 on which the irradiance is measured. Zero:
    // the plane perpendicular to the outgoing ray (irradiance at normal incidence).
    Vec3 receiver_normal{0.0};
    // Boxes of side <= min_box_size that are neither excluded nor proven to hold a
    // unique root become Newton starts (leaves).
    double min_box_size = 1.0 / 256.0;
    // Cap on boxes examined per sub-problem; past it the open boxes become leaves and
    // SolveStats::work_exceeded is set (solutions may then be missed).
    std::size_t max_boxes = 20000;
    int max_newton_iterations = 40;
    // Accepted roots may lie this far outside the closed triangle (barycentric units).
    double inside_slack = 1e-10;
    // The forward-traced ray must pass within trace_tolerance * |x2 - x1| of x2.
    double trace_tolerance = 1e-9;
    // Roots closer than this in (u, v) (max norm) are one solution.
    double dedup_distance = 1e-8;
};

// One admissible path light -> x1 -> x2.
struct SpecularPath {
    double u = 0.0, v = 0.0;  // barycentrics: x1 = p0 + u e1 + v e2
    Vec3 x1{0.0};
    Vec3 incident{0.0};        // unit, light -> x1
    Vec3 outgoing{0.0};        // unit, x1 -> x2 (the traced reflected / refracted ray)
    Vec3 shading_normal{0.0};  // unit n(u, v) as interpolated (not flipped)
    double eta = 1.0;          // relative index: 1 (R), 1/ior entering, ior exiting
    bool entering = true;      // light on the shading-normal side
    // E = cos(theta1) / r^2 * dA1 / dA2 for unit intensity, no Fresnel (path_irradiance).
    double irradiance = 0.0;
    // True when a Krawczyk test proved this root the only one of its box.
    bool isolated = false;
};

struct SolveStats {
    std::size_t boxes = 0;            // boxes examined
    std::size_t excluded = 0;         // proven root-free (interval or Krawczyk)
    std::size_t isolated = 0;         // proven to hold exactly one root (Krawczyk)
    std::size_t leaves = 0;           // unresolved boxes at min_box_size (or cap)
    std::size_t newton_starts = 0;
    std::size_t rejected = 0;         // converged roots failing admissibility / trace
    // Fast method, per sub-problem: triangle excluded by direction cones; Newton root
    // certified unique on [0, 1]^2; neither, so the interval search ran.
    std::size_t cone_excluded = 0;
    std::size_t certified = 0;
    std::size_t searched = 0;
    bool work_exceeded = false;       // max_boxes hit in some sub-problem
};

struct SolveResult {
    std::vector<SpecularPath> paths;
    SolveStats stats;
};

// Returns every admissible path light -> x1(u, v) -> x2 with u, v >= 0, u + v <= 1,
// admissibility as tests/support/forward_oracle.h: R needs the light on the
// shading-normal side and (g . (pL - x1)) (g . n) > 0, g = e1 x e2; T enters with
// eta = 1/ior when the light is on the shading-normal side, else exits with eta = ior
// (total internal reflection is no path); x2 must lie ahead of the traced ray.
// Degenerate triangles (geometry::Triangle::is_degenerate) have no paths.
// Guarantee: boxes are discarded only by outward-rounded interval arithmetic (residual
// or side signs exclude 0, or the Krawczyk image misses the box), so no root is lost
// there; the fast method skips that search only where it proves the same by other means
// (cone_exclusion.h: no root; a regular interval Jacobian on [0, 1]^2: F injective there,
// so a Newton root inside it is the only root). A root can be missed only in an
// unresolved leaf whose Newton start does not converge to it (near a fold, det J ~ 0, or
// two roots in one leaf), or when max_boxes is exceeded (stats.work_exceeded). Final
// acceptance is the double-precision trace.
SolveResult solve_paths_with_stats(const bounds::SpecularTriangle& tri, const Vec3& light,
                                   const Vec3& x2, Event event, double ior,
                                   const SolveOptions& options = {});

// solve_paths_with_stats(...).paths.
std::vector<SpecularPath> solve_paths(const bounds::SpecularTriangle& tri,
                                      const Vec3& light, const Vec3& x2, Event event,
                                      double ior, const SolveOptions& options = {});

// Irradiance at x2 = x1 + tau w_o on the plane through x2 with normal receiver_normal
// for the ray through (u, v), unit intensity, Fresnel and visibility 1:
//   E = cos(theta1) / r^2 * dA1 / dA2,  cos(theta1) = |g^ . w_i|,  dA1 = |g| du dv,
//   dA2 = |dX/du x dX/dv| du dv,  X(u, v) = hit of the forward map on that plane
// (ALGORITHM-render §6.3; derivatives exact by forward-mode dual numbers through
// interpolated normal, reflect / refract and the plane hit). For R, eta is unused;
// for T the side (entering or exiting) follows from the light. Returns 0 where the map
// is undefined (TIR, zero normal, ray parallel to the plane); +inf on a fold (dA2 = 0).
double path_irradiance(const bounds::SpecularTriangle& tri, const Vec3& light, double u,
                       double v, Event event, double ior, const Vec3& x2,
                       const Vec3& receiver_normal);

}  // namespace caustics::solve
