// SPDX-License-Identifier: Apache-2.0
// The JSON form of a table plan (common/bounds/table_plan.h) in the store's job rows, so
// that a server restarted after a crash reruns the job it was computing (doubles
// round-trip exactly; bounding parameters by bounds::for_each_bound_param).
#pragma once

#include <string>
#include <string_view>

#include "common/bounds/table_plan.h"
#include "common/util/result.h"

namespace caustics::jobs {

// Returns the plan as JSON text (its key excluded).
std::string plan_to_json(const bounds::TablePlan& plan);

// Returns the plan of plan_to_json text with its key recomputed (bounds::table_key), or
// invalid_argument when the text is malformed or the plan fails bounds::validate_plan.
Result<bounds::TablePlan> plan_from_json(std::string_view text);

}  // namespace caustics::jobs
