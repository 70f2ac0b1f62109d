// SPDX-License-Identifier: Apache-2.0
#include "common/bounds/table_plan.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string_view>

#include "common/bounds/table_key.h"
#include "common/scene/coordinate_limit.h"

namespace caustics::bounds {
namespace {

bool finite(const Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

tl::unexpected<Error> bad(const std::string& field, const std::string& what) {
    return fail(ErrorCode::invalid_argument, "precompute spec: " + field + ": " + what);
}

Result<void> check_vec(const Vec3& v, const std::string& field) {
    if (!finite(v))
        return bad(field, "not finite");
    return {};
}

// Positions and edges: finite and within the scene coordinate limit (one rule with the
// scene parser: common/scene/coordinate_limit.h).
Result<void> check_point(const Vec3& v, const std::string& field) {
    CAUSTICS_TRY(check_vec(v, field));
    if (!scene::within_coordinate_limit(v))
        return bad(field, scene::coordinate_limit_message());
    return {};
}

Result<void> check_material(const PlanMaterial& m, scene::Chain chain,
                            const std::string& field) {
    if (m.type != scene::MaterialType::conductor && m.type != scene::MaterialType::dielectric)
        return bad(field, "not a specular material (conductor or dielectric)");
    if (!chain_uses(chain, m.type))
        return bad(field,
                   std::string(scene::chain_name(chain)[0] == 'R' ? "an " : "a ") +
                       std::string(scene::chain_name(chain)) + " table needs " +
                       (chain_uses(chain, scene::MaterialType::conductor) ? "conductor"
                                                                          : "dielectric") +
                       " objects");
    if (m.type == scene::MaterialType::conductor) {
        CAUSTICS_TRY(check_vec(m.eta, field + ".eta"));
        CAUSTICS_TRY(check_vec(m.k, field + ".k"));
        if (!(m.eta.x > 0 && m.eta.y > 0 && m.eta.z > 0))
            return bad(field + ".eta", "must be > 0");
        if (!(m.k.x >= 0 && m.k.y >= 0 && m.k.z >= 0))
            return bad(field + ".k", "must be >= 0");
    } else {
        if (!std::isfinite(m.ior) || !(m.ior > 0.0))
            return bad(field + ".ior", "must be finite and > 0");
    }
    return {};
}

// Returns the plan of `spec` with the objects' hashes taken from `hash_of`.
template <typename HashOf>
TablePlan make_plan(const scene::Scene& scene, const TableSpec& spec, const BoundParams& params,
                    const std::vector<int>& objects, HashOf&& hash_of) {
    TablePlan p;
    p.chain = spec.chain;
    p.light_index = static_cast<std::uint32_t>(spec.light);
    p.light_position = scene.lights[static_cast<std::size_t>(spec.light)].position;
    const auto& r = scene.receivers[static_cast<std::size_t>(spec.receiver)];
    p.receiver = PlanReceiver{static_cast<std::uint32_t>(spec.receiver), r.quad, r.two_sided};
    for (int o : objects) {
        const auto object = static_cast<std::size_t>(o);
        const scene::Material& m = scene.material_of(object);
        PlanObject po;
        po.object_id = static_cast<std::uint32_t>(o);
        po.mesh_hash = hash_of(o);
        po.material = PlanMaterial{m.type, m.eta, m.k, m.ior};
        po.two_sided = scene.objects[object].two_sided;
        po.triangle_count = static_cast<std::uint32_t>(scene.mesh_of(object).triangle_count());
        p.objects.push_back(po);
    }
    p.grid_resolution = scene.caustics.grid_resolution;
    p.params = params;
    p.key = table_key(p);
    return p;
}

}  // namespace

bool chain_uses(scene::Chain chain, scene::MaterialType type) {
    const std::string_view name = scene::chain_name(chain);
    switch (type) {
    case scene::MaterialType::conductor: return name.find('R') != std::string_view::npos;
    case scene::MaterialType::dielectric: return name.find('T') != std::string_view::npos;
    case scene::MaterialType::diffuse: return false;
    }
    return false;
}

std::vector<int> specular_objects_for(const scene::Scene& scene, scene::Chain chain) {
    std::vector<int> out;
    for (std::size_t o = 0; o < scene.objects.size(); ++o)
        if (chain_uses(chain, scene.material_of(o).type) && !scene.objects[o].receiver)
            out.push_back(static_cast<int>(o));
    return out;
}

namespace {

// True when `objects` hold a conductor for each R and a dielectric for each T of `chain`.
bool has_every_vertex_kind(const scene::Scene& scene, scene::Chain chain,
                           const std::vector<int>& objects) {
    bool conductor = false, dielectric = false;
    for (int o : objects) {
        const scene::MaterialType t = scene.material_of(static_cast<std::size_t>(o)).type;
        conductor = conductor || t == scene::MaterialType::conductor;
        dielectric = dielectric || t == scene::MaterialType::dielectric;
    }
    return (conductor || !chain_uses(chain, scene::MaterialType::conductor)) &&
           (dielectric || !chain_uses(chain, scene::MaterialType::dielectric)) &&
           !objects.empty();
}

}  // namespace

std::vector<scene::Chain> table_chains(const scene::Scene& scene,
                                       std::vector<std::string>* skipped) {
    std::vector<scene::Chain> out;
    for (scene::Chain chain : scene.effects.chains) {
        if (!has_every_vertex_kind(scene, chain, specular_objects_for(scene, chain)))
            continue;
        out.push_back(chain);
        if (table::is_two_bounce(chain) && skipped)
            skipped->push_back(std::string(scene::chain_name(chain)) +
                               ": two-bounce tables are not computed yet: no table, so "
                               "only --mode lighttrace renders this chain's caustics");
    }
    return out;
}

TablePlan plan_table(const scene::Scene& scene, const TableSpec& spec,
                     const BoundParams& params) {
    return make_plan(scene, spec, params, specular_objects_for(scene, spec.chain), [&](int o) {
        return scene::hash_mesh(scene.mesh_of(static_cast<std::size_t>(o)));
    });
}

ScenePlan plan_tables(const scene::Scene& scene) {
    ScenePlan out;
    const BoundParams params = bound_params_of(scene);
    std::map<int, scene::MeshHash> hashes;  // object id -> hash, each computed once
    const auto hash_of = [&](int o) {
        auto it = hashes.find(o);
        if (it == hashes.end())
            it = hashes.emplace(o, scene::hash_mesh(scene.mesh_of(static_cast<std::size_t>(o))))
                     .first;
        return it->second;
    };
    for (scene::Chain chain : table_chains(scene, &out.skipped)) {
        const std::vector<int> objects = specular_objects_for(scene, chain);
        std::vector<TablePlan>& into =
            table::is_two_bounce(chain) ? out.two_bounce : out.tables;
        for (std::size_t l = 0; l < scene.lights.size(); ++l)
            for (std::size_t r = 0; r < scene.receivers.size(); ++r)
                into.push_back(
                    make_plan(scene, TableSpec{chain, static_cast<int>(l), static_cast<int>(r)},
                              params, objects, hash_of));
    }
    return out;
}

TableSpec spec_of(const TablePlan& plan) {
    return TableSpec{plan.chain, static_cast<int>(plan.light_index),
                     static_cast<int>(plan.receiver.index)};
}

std::vector<scene::MeshHash> mesh_hashes_of(const TablePlan& plan) {
    std::vector<scene::MeshHash> out;
    out.reserve(plan.objects.size());
    for (const PlanObject& o : plan.objects)
        out.push_back(o.mesh_hash);
    return out;
}

Result<void> check_computable(const TablePlan& plan) {
    if (table::is_two_bounce(plan.chain))
        return bad("chain", std::string(scene::chain_name(plan.chain)) +
                                ": two-bounce tables are not computed yet (this version "
                                "computes R and T tables only)");
    return {};
}

Result<void> validate_plan(const TablePlan& p) {
    if (scene::chain_name(p.chain) == "?")
        return bad("chain", "unknown chain");
    if (p.light_index > k_max_plan_index)
        return bad("light_index", "above " + std::to_string(k_max_plan_index));
    CAUSTICS_TRY(check_point(p.light_position, "light_position"));
    if (p.receiver.index > k_max_plan_index)
        return bad("receiver.receiver_index", "above " + std::to_string(k_max_plan_index));
    CAUSTICS_TRY(check_point(p.receiver.quad.origin, "receiver.origin"));
    CAUSTICS_TRY(check_point(p.receiver.quad.edge_u, "receiver.edge_u"));
    CAUSTICS_TRY(check_point(p.receiver.quad.edge_v, "receiver.edge_v"));
    if (p.receiver.quad.is_degenerate())
        return bad("receiver", "zero-area quad (edge_u x edge_v vanishes)");
    if (p.objects.empty())
        return bad("objects", "no specular object");
    for (std::size_t k = 0; k < p.objects.size(); ++k) {
        const std::string field = "objects[" + std::to_string(k) + "]";
        const PlanObject& o = p.objects[k];
        if (o.object_id > k_max_plan_index)
            return bad(field + ".object_id", "above " + std::to_string(k_max_plan_index));
        if (k > 0 && o.object_id <= p.objects[k - 1].object_id)
            return bad(field + ".object_id", "object ids must be strictly increasing");
        CAUSTICS_TRY(check_material(o.material, p.chain, field + ".material"));
    }
    for (const scene::MaterialType kind :
         {scene::MaterialType::conductor, scene::MaterialType::dielectric}) {
        const bool present =
            std::any_of(p.objects.begin(), p.objects.end(),
                        [&](const PlanObject& o) { return o.material.type == kind; });
        if (chain_uses(p.chain, kind) && !present)
            return bad(
                "objects",
                std::string(scene::chain_name(p.chain)) + " needs a " +
                    (kind == scene::MaterialType::conductor ? "conductor" : "dielectric") +
                    " object for its " + (kind == scene::MaterialType::conductor ? "R" : "T") +
                    " vertex");
    }
    if (p.grid_resolution < 1 || p.grid_resolution > k_max_bounds_res)
        return bad("grid_resolution", std::to_string(p.grid_resolution) + " is outside [1, " +
                                          std::to_string(k_max_bounds_res) + "]");
    return validate_bound_params(p.params, "precompute spec: params.");
}

}  // namespace caustics::bounds
