// SPDX-License-Identifier: Apache-2.0
// The two-bounce part of the caustic estimator (caustic_estimator.h): one ordered pair
// (T1 on the light side, T2 on the receiver side) at a receiver point x. Every admissible
// path L -> x1 -> x2 -> x of the pair comes from solve::solve_two_vertex_paths (exclusion
// and isolation over T1's (u1, v1), ALGORITHM-two-bounce §6; the fix of §6.4's biased
// seeds: no seed, all roots), and contributes
//   F1 F2 I E_j  (times w_B in automatic mode),
// E_j the composite map's irradiance on the receiver plane (unit intensity, no Fresnel;
// the quantity the pair's table bound covers), F_k the vertex factors of path_terms.h
// (conductor reflectance per channel at R, 1 - F at T, no eta^2), and visibility of the
// three segments light -> x1, x1 -> x2, x2 -> x against every object (the bounder takes
// visibility as 1; §8 item 8: blockers inside a closed mesh are caught here).
#include <cmath>

#include <glm/geometric.hpp>

#include "client/render/caustic_estimator.h"
#include "client/render/path_terms.h"
#include "common/solve/two_vertex_solve.h"

namespace caustics::render {

Spectrum CausticEstimator::pair_contribution(std::size_t table_index, std::uint32_t tuple,
                                             std::uint32_t tuple2, const Vec3& x,
                                             ReceiverSide side, IntegratorStats* stats,
                                             const BoundedMis* mis,
                                             double probability) const {
    const Prepared& p = m_tables[table_index];
    const table::TableHeader& h = p.table->header();
    if (tuple2 == table::k_no_tuple)
        return Spectrum(0.0);
    const table::TupleRef a = h.tuples.decode(tuple), b = h.tuples.decode(tuple2);
    const geometry::Mesh& mesh1 = m_scene->mesh_of(a.object);
    const geometry::Mesh& mesh2 = m_scene->mesh_of(b.object);
    if (mesh1.is_degenerate(a.triangle) || mesh2.is_degenerate(b.triangle))
        return Spectrum(0.0);
    const scene::Material& mat1 = m_scene->material_of(a.object);
    const scene::Material& mat2 = m_scene->material_of(b.object);
    const geometry::Receiver& quad = m_scene->receivers[h.receiver].quad;
    const Vec3 n_r = quad.normal();
    const Vec2 uv = quad.uv_of(x);
    const solve::ChainVertex first{bounds::specular_triangle_of(mesh1, a.triangle), p.event,
                                   mat1.ior};
    const solve::ChainVertex second{bounds::specular_triangle_of(mesh2, b.triangle), p.event2,
                                    mat2.ior};
    solve::TwoVertexSolveOptions options = m_options.two_vertex_solve;
    // Paths to the back side only where the receiver takes them (two-sided receivers).
    options.receiver_two_sided = side != ReceiverSide::front;
    const solve::TwoVertexSolveResult solved =
        solve::solve_two_vertex_paths(first, second, p.light, quad, uv.x, uv.y, options);
    if (stats) {
        ++stats->tuples_solved;
        stats->paths_found += solved.paths.size();
        stats->work_exceeded += solved.stats.work_exceeded ? 1 : 0;
    }
    Spectrum sum(0.0);
    for (const solve::TwoVertexPath& path : solved.paths) {
        if (!arrives_on(side, path.x2, x, n_r))
            continue;  // one-sided receiver: light from behind is not received
        if (m_embree->occluded(p.light, path.x1, k_shadow_epsilon) ||
            m_embree->occluded(path.x1, path.x2, k_shadow_epsilon) ||
            m_embree->occluded(path.x2, x, k_shadow_epsilon))
            continue;
        if (stats)
            ++stats->paths_visible;
        if (!std::isfinite(path.irradiance)) {
            // +inf only exactly on a fold: a zero-measure set of receiver points.
            if (stats)
                ++stats->nonfinite;
            continue;
        }
        const VertexTerms t1 = vertex_terms(path.d0, path.n1, p.event, mat1);
        const VertexTerms t2 = vertex_terms(path.d1, path.n2, p.event2, mat2);
        double weight = 1.0;
        if (mis)  // w_B = h(p_cam P_T, N q1 q2 E_j / Omega) (mis_weights.h)
            weight = bounded_path_weight(mis->heuristic, mis->camera_density, probability,
                                         (*mis->photons_per_sr)[p.light_index],
                                         t1.branch * t2.branch, path.irradiance);
        sum += t1.fresnel * t2.fresnel * p.intensity * (path.irradiance * weight);
    }
    return sum;
}

}  // namespace caustics::render
