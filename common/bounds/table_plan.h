// SPDX-License-Identifier: Apache-2.0
// TablePlan: which tables a scene needs and everything one of them depends on (chain,
// light, receiver, specular objects with their mesh hashes and materials, grid
// resolution, bounding parameters, cache key). The one place that decides this: the
// bounder (compute_tables), the worker's requests (client/net), the light tracer's
// covered chains (client/render) and the server (which receives a plan as a
// caustics.v1.PrecomputeSpec, proto/codec) all use plan_tables / TablePlan.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/bounds/bound_params.h"
#include "common/geometry/receiver.h"
#include "common/scene/mesh_hash.h"
#include "common/scene/scene.h"
#include "common/table/table.h"
#include "common/util/result.h"

namespace caustics::bounds {

// Largest object id, light index and receiver index a plan may name (checked on plans
// that arrive from elsewhere).
inline constexpr std::uint32_t k_max_plan_index = 65535;

// What one table covers.
struct TableSpec {
    scene::Chain chain = scene::Chain::R;
    int light = 0;     // index into Scene::lights
    int receiver = 0;  // index into Scene::receivers
};

// A specular material: conductor (eta, k per channel) or dielectric (ior).
struct PlanMaterial {
    scene::MaterialType type = scene::MaterialType::conductor;
    Vec3 eta{1.0};   // conductor (not a bound input; informative)
    Vec3 k{0.0};     // conductor (not a bound input; informative)
    Real ior = 1.5;  // dielectric
};

// One specular object of the chain: its id in the scene and its mesh by content hash.
struct PlanObject {
    std::uint32_t object_id = 0;
    scene::MeshHash mesh_hash;  // scene::hash_mesh of its world-space mesh
    PlanMaterial material;
    bool two_sided = false;
    // Triangles of its mesh where the mesh is at hand (the worker); 0 in a plan decoded
    // from the wire (the server counts the stored mesh).
    std::uint32_t triangle_count = 0;
};

struct PlanReceiver {
    std::uint32_t index = 0;  // into the scene's Scene::receivers
    geometry::Receiver quad;
    bool two_sided = false;
};

struct TablePlan {
    scene::Chain chain = scene::Chain::R;
    std::uint32_t light_index = 0;  // into the scene's Scene::lights
    Vec3 light_position{0.0};
    PlanReceiver receiver;
    std::vector<PlanObject> objects;  // strictly increasing object_id
    int grid_resolution = 0;
    BoundParams params;
    // table_key(*this): set by plan_table / plan_tables, and by whoever decodes a plan
    // (it is not part of the wire or JSON form).
    table::TableKey key{};
};

// The tables a scene calls for.
struct ScenePlan {
    // One-bounce tables (R, T): what compute_tables computes and a worker requests.
    std::vector<TablePlan> tables;  // chain (scene.effects order), light, receiver
    // Two-bounce tables (RR, RT, TR, TT), same order: planned (objects, key) but not
    // computed yet (issue 12: no pair bounder), so they are neither computed nor sent to
    // a server; each chain has a line in `skipped`. The light tracer covers them
    // (render::covered_chains(scene)).
    std::vector<TablePlan> two_bounce;
    std::vector<std::string> skipped;  // chains called for that get no table, with reason
};

// Returns true when the object kind `type` may hold a vertex of `chain`: conductors the R
// vertices, dielectrics the T vertices (CONTRACT.md "Admissible vertex").
bool chain_uses(scene::Chain chain, scene::MaterialType type);

// Returns the object ids (receivers excluded) whose material may hold a vertex of
// `chain`, in object order: R conductors, T dielectrics, RR conductors, TT dielectrics,
// RT and TR both (the union over the two vertices: one tuple space covers them).
std::vector<int> specular_objects_for(const scene::Scene& scene, scene::Chain chain);

// Returns the chains of scene.effects that get tables (planned), in scene.effects order:
// every chain with an object for each of its vertex kinds (RT and TR need a conductor
// and a dielectric). Each two-bounce chain among them is also appended to `skipped` (when
// given): its tables are not computed yet. plan_tables makes one table per (chain,
// light, receiver) of these.
std::vector<scene::Chain> table_chains(const scene::Scene& scene,
                                       std::vector<std::string>* skipped);

// Returns the plan of table `spec` of `scene` with bounding parameters `params` (the
// objects specular_objects_for lists, hashed with scene::hash_mesh), key included.
TablePlan plan_table(const scene::Scene& scene, const TableSpec& spec,
                     const BoundParams& params);

// Returns the plans of every table the scene calls for: each chain of table_chains, for
// every light and receiver, with bound_params_of(scene); one-bounce plans in `tables`,
// two-bounce plans in `two_bounce` (listed in `skipped`: not computed yet). Hashes each
// specular mesh once. Never fails.
ScenePlan plan_tables(const scene::Scene& scene);

// Returns success when the bounder can compute `plan` today, else invalid_argument
// "precompute spec: chain: RR: two-bounce tables are not computed yet ..." (R and T only
// until the pair bounder lands). The server checks it before it queues a job.
Result<void> check_computable(const TablePlan& plan);

// Returns the chain and indices of the plan.
TableSpec spec_of(const TablePlan& plan);

// Returns the mesh hashes of the plan's objects, in object order.
std::vector<scene::MeshHash> mesh_hashes_of(const TablePlan& plan);

// Returns success, or invalid_argument "precompute spec: <field>: ..." naming the first
// bad field: non-finite numbers; indices above k_max_plan_index; object ids not
// strictly increasing; no object; a material the chain has no vertex for (chain_uses:
// R, RR conductors; T, TT dielectrics; RT, TR either), no object for one of the chain's
// vertex kinds, or a material out of range (eta > 0, k >= 0, ior > 0); a
// degenerate receiver quad; grid resolution outside [1, k_max_bounds_res]; bounding
// parameters outside their ranges (validate_bound_params).
Result<void> validate_plan(const TablePlan& plan);

// Dense per-thread splat grids cost 16 bytes per cell: 4096^2 cells = 256 MiB per thread.
inline constexpr int k_max_bounds_res = 4096;

}  // namespace caustics::bounds
