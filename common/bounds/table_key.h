// SPDX-License-Identifier: Apache-2.0
// Cache key of a (light, receiver, chain) table (DESIGN.md §2): XXH3-128 over delimited
// fields of its TablePlan, nothing view-dependent.
#pragma once

#include <string>

#include "common/bounds/bound_params.h"
#include "common/bounds/table_plan.h"
#include "common/scene/scene.h"
#include "common/table/table.h"

namespace caustics::bounds {

// Bumped whenever the bounder's output for the same inputs may change.
inline constexpr int k_bounder_version = 1;
// Bumped whenever the pair bounder's output (two-bounce tables: pair_candidates.h,
// pair_bounder.h) may change for the same inputs. In the key text of two-bounce tables
// only ("pair_bounder=N"), so a pair-bounder change recomputes RR / RT / TR / TT tables
// and leaves every R and T key as it was.
inline constexpr int k_pair_bounder_version = 1;

// Returns the text that is hashed into the key, one "name=value" field per line:
// table format and bounder versions (two-bounce chains: and the pair bounder version),
// chain, light position, receiver quad (and, for two-bounce chains, whether it is
// two-sided), grid resolution, every bounding parameter (for_each_bound_param order), and
// per specular
// object of the chain its id, content hash, for two-bounce chains its kind
// ("material=conductor" / "material=dielectric"), and for dielectrics its IOR (the text
// of R and T tables is unchanged by the two-bounce fields). Doubles (integers too) are
// printed with 17 significant digits.
std::string describe_table_key(const TablePlan& plan);

// Returns XXH3-128 of describe_table_key(plan).
table::TableKey table_key(const TablePlan& plan);

// The same for plan_table(scene, spec, params).
std::string describe_table_key(const scene::Scene& scene, const TableSpec& spec,
                               const BoundParams& params);
table::TableKey table_key(const scene::Scene& scene, const TableSpec& spec,
                          const BoundParams& params);

// Returns the table header's parameters text: a JSON object of the scene-settable
// parameters (BoundParamInfo::scene_field), the grid resolution and the bounder version.
std::string header_parameters_text(const TablePlan& plan);

}  // namespace caustics::bounds
