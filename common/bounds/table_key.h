// SPDX-License-Identifier: Apache-2.0
// Cache key of a (light, receiver, chain) table (DESIGN.md §2): XXH3-128 over delimited
// fields, nothing view-dependent.
#pragma once

#include <string>

#include "common/bounds/bound_params.h"
#include "common/scene/scene.h"
#include "common/table/table.h"

namespace caustics::bounds {

// Bumped whenever the bounder's output for the same inputs may change.
inline constexpr int k_bounder_version = 1;

// What one table covers.
struct TableSpec {
    scene::Chain chain = scene::Chain::R;
    int light = 0;     // index into Scene::lights
    int receiver = 0;  // index into Scene::receivers
};

// Returns the text that is hashed into the key, one "name=value" field per line:
// table format and bounder versions, chain, light position, receiver quad, grid
// resolution, every bounding parameter, and per specular object of the chain its id,
// content hash and IOR (T). Doubles are printed with 17 significant digits.
std::string describe_table_key(const scene::Scene& scene, const TableSpec& spec,
                               const BoundParams& params);

// Returns XXH3-128 of describe_table_key(...).
table::TableKey table_key(const scene::Scene& scene, const TableSpec& spec,
                          const BoundParams& params);

// Returns the bounding parameters of the scene (its "caustics" section).
BoundParams bound_params_of(const scene::Scene& scene);

// Returns the object ids whose material is the specular kind of a one-bounce chain
// (R: conductors, T: dielectrics), in object order.
std::vector<int> specular_objects_for(const scene::Scene& scene, scene::Chain chain);

}  // namespace caustics::bounds
