// SPDX-License-Identifier: Apache-2.0
#include "client/render/area_caustics.h"

#include <cmath>

#include <glm/geometric.hpp>

#include "client/render/area_light.h"
#include "client/render/path_terms.h"
#include "common/bounds/chain_polynomials.h"
#include "common/bounds/table_plan.h"

namespace caustics::render {

std::vector<AreaChain> area_chains(const scene::Scene& scene) {
    std::vector<AreaChain> out;
    for (const scene::Chain chain : bounds::table_chains(scene, nullptr)) {
        if (table::is_two_bounce(chain))
            continue;  // one specular vertex only (this estimator's solver)
        std::vector<std::uint32_t> objects;
        for (const int o : bounds::specular_objects_for(scene, chain))
            objects.push_back(static_cast<std::uint32_t>(o));
        for (std::size_t l = 0; l < scene.area_lights.size(); ++l)
            for (std::size_t r = 0; r < scene.receivers.size(); ++r)
                out.push_back(AreaChain{chain, l, r, objects});
    }
    return out;
}

AreaCausticEstimator::AreaCausticEstimator(const scene::Scene& scene,
                                           const EmbreeScene& embree,
                                           const solve::SolveOptions& solve)
    : m_scene(&scene),
      m_embree(&embree),
      m_solve(solve),
      m_chains(area_chains(scene)),
      m_by_receiver(scene.receivers.size()) {
    for (std::size_t k = 0; k < m_chains.size(); ++k)
        m_by_receiver[m_chains[k].receiver].push_back(k);
}

Spectrum AreaCausticEstimator::from_light_point(std::size_t chain_index,
                                                const Vec3& light_point,
                                                const Vec3& light_normal, const Vec3& x,
                                                ReceiverSide side,
                                                IntegratorStats* stats) const {
    const AreaChain& c = m_chains[chain_index];
    const scene::AreaLight& light = m_scene->area_lights[c.light];
    const Vec3 n_r = m_scene->receivers[c.receiver].quad.normal();
    const solve::Event event =
        c.chain == scene::Chain::R ? solve::Event::reflection : solve::Event::refraction;
    solve::SolveOptions opt = m_solve;
    opt.receiver_normal = n_r;  // E_j per unit area of the receiver plane
    Spectrum sum(0.0);
    for (const std::uint32_t object : c.objects) {
        const geometry::Mesh& mesh = m_scene->mesh_of(object);
        const scene::Material& mat = m_scene->material_of(object);
        for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
            if (mesh.is_degenerate(t))
                continue;
            const bounds::SpecularTriangle tri = bounds::specular_triangle_of(mesh, t);
            const solve::SolveResult solved =
                solve::solve_paths_with_stats(tri, light_point, x, event, mat.ior, opt);
            if (stats) {
                ++stats->tuples_solved;
                stats->paths_found += solved.paths.size();
                stats->work_exceeded += solved.stats.work_exceeded ? 1 : 0;
            }
            for (const solve::SpecularPath& path : solved.paths) {
                if (!arrives_on(side, path.x1, x, n_r))
                    continue;
                const Vec3 to_x1 = path.x1 - light_point;
                const double len = glm::length(to_x1);
                const double cos_l = len > 0.0 ? glm::dot(light_normal, to_x1) / len : 0.0;
                if (!(cos_l > 0.0))
                    continue;  // the light point emits nothing towards x1
                if (m_embree->occluded(light_point, path.x1, k_shadow_epsilon) ||
                    m_embree->occluded(path.x1, x, k_shadow_epsilon))
                    continue;
                if (stats)
                    ++stats->paths_visible;
                if (!std::isfinite(path.irradiance)) {
                    if (stats)
                        ++stats->nonfinite;  // on a fold: zero measure (caustic_estimator)
                    continue;
                }
                sum += path_fresnel(path, event, mat) * light.radiance *
                       (cos_l * path.irradiance);
            }
        }
    }
    return sum;
}

Spectrum AreaCausticEstimator::irradiance(std::size_t receiver, const Vec3& x,
                                          ReceiverSide side, SampleRng& rng,
                                          IntegratorStats* stats) const {
    if (receiver >= m_by_receiver.size() || m_by_receiver[receiver].empty())
        return Spectrum(0.0);
    const Vec2 uv = m_scene->receivers[receiver].quad.uv_of(x);
    if (!(uv.x >= 0.0 && uv.x <= 1.0 && uv.y >= 0.0 && uv.y <= 1.0))
        return Spectrum(0.0);
    Spectrum sum(0.0);
    for (const std::size_t k : m_by_receiver[receiver]) {
        const double xi1 = rng.uniform(), xi2 = rng.uniform();
        const AreaLightSample y =
            sample_area_light(m_scene->area_lights[m_chains[k].light], xi1, xi2);
        if (stats)
            ++stats->lookups;
        // One light point of pdf 1 / A: the point-light estimate times A.
        sum += from_light_point(k, y.point, y.normal, x, side, stats) * y.area;
    }
    return sum;
}

}  // namespace caustics::render
