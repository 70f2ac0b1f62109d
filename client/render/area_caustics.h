// SPDX-License-Identifier: Apache-2.0
// AreaCausticEstimator: the caustic irradiance from area lights at a receiver point, in
// every mode that estimates caustics on camera paths (bounded and enumerate). There are
// no bounds over a whole area light yet (issue 13 item 2), so no table lists the tuples
// that can reach a cell from SOME light point: this estimator solves EVERY triangle of
// the chain's specular objects (P_T = 1 for all tuples, table-free, unbiased) for one
// light point sampled by area per (light, receiver, chain) and lookup:
//   E(x) ~= sum_{triangles T} sum_{paths j in T from y} F_j L cos_l(y -> x1_j) A E_j(y)
// with y uniform on the light (pdf 1 / A, area_light.h), E_j(y) the solver's irradiance
// of a unit-intensity point light at y (solve::SpecularPath::irradiance), cos_l the
// emission cosine at y towards the path's specular vertex x1_j (0 behind a one-sided
// quad), F_j the Fresnel factor as in caustic_estimator.cpp, and both segments'
// visibility. Point-light bounds are never used for an area light. Its cost is one
// solve per triangle per lookup: fine for small casters, slow for big meshes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "client/render/caustic_estimator.h"

namespace caustics::render {

// One (area light, receiver, chain) whose caustic light is estimated, and the objects
// holding the chain's specular vertex (bounds::specular_objects_for).
struct AreaChain {
    scene::Chain chain = scene::Chain::R;
    std::size_t light = 0;     // into Scene::area_lights
    std::size_t receiver = 0;  // into Scene::receivers
    std::vector<std::uint32_t> objects;
};

// Returns the chains of area lights: every one-bounce chain of bounds::table_chains (the
// chains point lights get tables for; two-bounce chains are left to the light tracer,
// area_covered_chains) with its objects, for every area light and
// receiver, in (chain, light, receiver) order.
std::vector<AreaChain> area_chains(const scene::Scene& scene);

class AreaCausticEstimator {
public:
    // References must outlive the object.
    AreaCausticEstimator(const scene::Scene& scene, const EmbreeScene& embree,
                         const solve::SolveOptions& solve);

    // Returns the caustic irradiance (W/m^2 per channel) of all area lights at x on
    // receiver `receiver` arriving on `side`; 0 for x outside the quad. Draws two
    // uniforms per (light, chain) of the receiver. Thread-safe.
    Spectrum irradiance(std::size_t receiver, const Vec3& x, ReceiverSide side,
                        SampleRng& rng, IntegratorStats* stats) const;

    // Returns sum_j F_j L cos_l E_j over every triangle of chain `chain_index` for the
    // light point (point, normal) (not divided by its pdf). Thread-safe.
    Spectrum from_light_point(std::size_t chain_index, const Vec3& light_point,
                              const Vec3& light_normal, const Vec3& x, ReceiverSide side,
                              IntegratorStats* stats) const;

    const std::vector<AreaChain>& chains() const { return m_chains; }

private:
    const scene::Scene* m_scene;
    const EmbreeScene* m_embree;
    solve::SolveOptions m_solve;
    std::vector<AreaChain> m_chains;
    std::vector<std::vector<std::size_t>> m_by_receiver;  // chain indices per receiver
};

}  // namespace caustics::render
