// SPDX-License-Identifier: Apache-2.0
// TableSummary: counts over a decoded table for InspectTable (a coarse heat map).
#pragma once

#include <cstdint>
#include <vector>

#include "common/table/table.h"

namespace caustics::service {

struct TableSummary {
    std::vector<std::uint32_t> object_ids;       // the tuple space, in order
    std::vector<std::uint32_t> triangle_counts;  // same order
    std::vector<std::uint64_t> entries_per_row;  // res values, row j = v band
    std::uint64_t max_entries_per_cell = 0;
    std::uint64_t nonempty_cells = 0;
    std::uint64_t unbounded_entries = 0;  // bound >= bounds::k_unbounded (no finite bound)
    double max_bound = 0.0;               // largest bound below k_unbounded
};

// Returns the summary of `table`.
TableSummary summarize_table(const table::Table& table);

}  // namespace caustics::service
