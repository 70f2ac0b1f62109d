// SPDX-License-Identifier: Apache-2.0
// SliceSpec: the part of a scene one (light, receiver, chain) table depends on, and the
// equivalent scene::Scene the server rebuilds from it, so that common/bounds computes the
// same key (bounds::table_key) and the same table as a worker holding the full scene.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/bounds/bound_params.h"
#include "common/bounds/table_key.h"
#include "common/geometry/mesh.h"
#include "common/geometry/receiver.h"
#include "common/scene/mesh_hash.h"
#include "common/scene/scene.h"
#include "common/util/result.h"

namespace caustics::jobs {

// Largest object id, light index and receiver index a slice may name (the rebuilt scene
// has that many placeholder entries).
inline constexpr std::uint32_t k_max_slice_index = 65535;

// A specular material: conductor (eta, k per channel) or dielectric (ior).
struct SliceMaterial {
    scene::MaterialType type = scene::MaterialType::conductor;
    Vec3 eta{1.0};   // conductor
    Vec3 k{0.0};     // conductor
    Real ior = 1.5;  // dielectric
};

// One specular object of the chain: its id in the worker's scene and its mesh by hash.
struct SliceObject {
    std::uint32_t object_id = 0;
    scene::MeshHash mesh_hash;
    SliceMaterial material;
    bool two_sided = false;
};

struct SliceReceiver {
    std::uint32_t index = 0;  // into the worker's Scene::receivers
    geometry::Receiver quad;
    bool two_sided = false;
};

struct SliceSpec {
    scene::Chain chain = scene::Chain::R;
    std::uint32_t light_index = 0;  // into the worker's Scene::lights
    Vec3 light_position{0.0};
    SliceReceiver receiver;
    std::vector<SliceObject> objects;  // strictly increasing object_id
    int grid_resolution = 0;
    bounds::BoundParams params;
};

// Returns the slice of table `spec` of `scene` with bounding parameters `params`: the
// objects bounds::specular_objects_for lists, hashed with scene::hash_mesh. What a
// worker sends (as caustics.v1.PrecomputeSpec).
SliceSpec slice_of_scene(const scene::Scene& scene, const bounds::TableSpec& spec,
                         const bounds::BoundParams& params);

// Returns success, or invalid_argument naming the first bad field: chain not R or T;
// non-finite numbers; indices above k_max_slice_index; object ids not strictly
// increasing; no object; a material that does not match the chain (R: conductor,
// T: dielectric) or is out of range (eta > 0, k >= 0, ior > 0); a degenerate receiver
// quad; grid resolution outside [1, bounds::k_max_bounds_res]; bounding parameters the
// bounder cannot use (alpha > 1, sigma > 0, min_box in (0, 1], tolerance >= 0,
// sign_split_min_area >= 0, min_irradiance_floor > 0, max_nodes_per_triangle >= 1).
Result<void> validate_slice(const SliceSpec& slice);

// Returns the mesh hashes of the slice's objects, in object order.
std::vector<scene::MeshHash> slice_mesh_hashes(const SliceSpec& slice);

// Returns the table spec (chain, light, receiver indices) of the slice.
bounds::TableSpec table_spec_of(const SliceSpec& slice);

// Returns an equivalent scene: objects[k].object_id holds the k-th slice object with
// meshes[k] (in the same order), every other id up to the largest one a diffuse
// placeholder with no triangles; lights and receivers sized to hold the slice's indices.
// bounds::table_key and bounds::compute_table give on it what they give on the worker's
// scene. Fails invalid_argument when validate_slice fails or meshes.size() differs.
Result<scene::Scene> build_scene(const SliceSpec& slice, std::vector<geometry::Mesh> meshes);

// Returns the slice as JSON text (doubles round-trip exactly), for the store's job rows.
std::string slice_to_json(const SliceSpec& slice);

// Returns the slice of slice_to_json text, or invalid_argument when it is malformed.
Result<SliceSpec> slice_from_json(std::string_view text);

}  // namespace caustics::jobs
