// SPDX-License-Identifier: Apache-2.0
#include "server/service/table_summary.h"

#include <algorithm>

#include "common/bounds/bound_params.h"

namespace caustics::service {

TableSummary summarize_table(const table::Table& table) {
    TableSummary s;
    for (const table::TupleObject& o : table.header().tuples.objects()) {
        s.object_ids.push_back(o.object);
        s.triangle_counts.push_back(o.triangle_count);
    }
    const std::uint32_t res = table.res();
    s.entries_per_row.assign(res, 0);
    const auto offsets = table.cell_offsets();
    for (std::uint32_t j = 0; j < res; ++j)
        for (std::uint32_t i = 0; i < res; ++i) {
            const std::size_t c = std::size_t{j} * res + i;
            const std::uint64_t n = offsets[c + 1] - offsets[c];
            s.entries_per_row[j] += n;
            s.nonempty_cells += n > 0 ? 1 : 0;
        }
    s.max_entries_per_cell = table.max_entries_per_cell();
    for (float b : table.bounds()) {
        if (static_cast<double>(b) >= bounds::k_unbounded)
            ++s.unbounded_entries;
        else
            s.max_bound = std::max(s.max_bound, static_cast<double>(b));
    }
    return s;
}

}  // namespace caustics::service
