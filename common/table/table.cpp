// SPDX-License-Identifier: Apache-2.0
// Table: validation of the CSR invariants, cell access and lookup.
#include "common/table/table.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "common/util/check.h"

namespace caustics::table {

namespace {

tl::unexpected<Error> invalid(std::string message) {
    return fail(ErrorCode::invalid_argument, "table: " + std::move(message));
}

std::string cell_name(std::uint64_t c, std::uint32_t res) {
    return "cell (" + std::to_string(c % res) + ", " + std::to_string(c / res) + ")";
}

} // namespace

bool is_two_bounce(Chain chain) {
    return chain == Chain::RR || chain == Chain::RT || chain == Chain::TR ||
           chain == Chain::TT;
}

Result<void> validate(const TableHeader& header,
                      std::span<const std::uint64_t> cell_offsets,
                      std::span<const std::uint32_t> tuples,
                      std::span<const std::uint32_t> tuples2,
                      std::span<const float> bounds) {
    const std::uint32_t res = header.res;
    if (res < 1 || res > k_max_table_res)
        return invalid("res " + std::to_string(res) + " is outside [1, " +
                       std::to_string(k_max_table_res) + "]");
    const std::uint64_t cells = std::uint64_t{res} * res;
    if (cell_offsets.size() != cells + 1)
        return invalid("expected " + std::to_string(cells + 1) + " cell offsets, got " +
                       std::to_string(cell_offsets.size()));
    const std::uint64_t n = bounds.size();
    const bool two = is_two_bounce(header.chain);
    if (tuples.size() != n || tuples2.size() != (two ? n : 0))
        return invalid("per-entry arrays have inconsistent lengths");
    if (cell_offsets[0] != 0)
        return invalid("the first cell offset is not 0");
    if (cell_offsets[cells] != n)
        return invalid("the last cell offset " + std::to_string(cell_offsets[cells]) +
                       " is not the entry count " + std::to_string(n));
    const std::uint32_t tuple_count = header.tuples.size();
    for (std::uint64_t c = 0; c < cells; ++c) {
        const std::uint64_t begin = cell_offsets[c], end = cell_offsets[c + 1];
        if (end < begin || end > n)
            return invalid("cell offsets decrease or overrun at " + cell_name(c, res));
        for (std::uint64_t k = begin; k < end; ++k) {
            if (tuples[k] >= tuple_count || (two && tuples2[k] >= tuple_count))
                return invalid("entry " + std::to_string(k) + " of " + cell_name(c, res) +
                               " has a tuple id outside [0, " +
                               std::to_string(tuple_count) + ")");
            if (std::isnan(bounds[k]) || std::signbit(bounds[k]))
                return invalid("entry " + std::to_string(k) + " of " + cell_name(c, res) +
                               " has a NaN or negative bound");
            if (k == begin)
                continue;
            // Descending bounds; among equal bounds strictly ascending (tuple, tuple2).
            bool ordered = bounds[k - 1] > bounds[k];
            if (bounds[k - 1] == bounds[k]) {
                std::uint32_t a2 = two ? tuples2[k - 1] : 0, b2 = two ? tuples2[k] : 0;
                ordered =
                    tuples[k - 1] < tuples[k] || (tuples[k - 1] == tuples[k] && a2 < b2);
            }
            if (!ordered)
                return invalid(cell_name(c, res) + " is not sorted at entry " +
                               std::to_string(k));
        }
    }
    return {};
}

Result<Table> Table::make(TableHeader header, std::vector<std::uint64_t> cell_offsets,
                          std::vector<std::uint32_t> tuples,
                          std::vector<std::uint32_t> tuples2, std::vector<float> bounds) {
    CAUSTICS_TRY(validate(header, cell_offsets, tuples, tuples2, bounds));
    Table table;
    for (std::size_t c = 0; c + 1 < cell_offsets.size(); ++c)
        table.m_max_entries_per_cell =
            std::max(table.m_max_entries_per_cell, cell_offsets[c + 1] - cell_offsets[c]);
    table.m_header = std::move(header);
    table.m_cell_offsets = std::move(cell_offsets);
    table.m_tuples = std::move(tuples);
    table.m_tuples2 = std::move(tuples2);
    table.m_bounds = std::move(bounds);
    return table;
}

CellView Table::cell(std::uint32_t i, std::uint32_t j) const {
    const std::uint32_t res = m_header.res;
    CAUSTICS_CHECK(i < res && j < res);
    const std::size_t c = std::size_t{j} * res + i;
    const std::size_t begin = m_cell_offsets[c];
    const std::size_t count = m_cell_offsets[c + 1] - begin;
    std::span<const std::uint32_t> tuples2;
    if (!m_tuples2.empty())
        tuples2 = std::span<const std::uint32_t>(m_tuples2).subspan(begin, count);
    return CellView(std::span<const std::uint32_t>(m_tuples).subspan(begin, count),
                    tuples2, std::span<const float>(m_bounds).subspan(begin, count));
}

std::optional<TableEntry> Table::find(std::uint32_t i, std::uint32_t j,
                                      std::uint32_t tuple, std::uint32_t tuple2) const {
    CellView view = cell(i, j);
    for (std::size_t k = 0; k < view.size(); ++k) {
        TableEntry entry = view[k];
        if (entry.tuple == tuple && entry.tuple2 == tuple2)
            return entry;
    }
    return std::nullopt;
}

std::size_t Table::bytes() const {
    return sizeof(Table) + m_cell_offsets.capacity() * sizeof(std::uint64_t) +
           (m_tuples.capacity() + m_tuples2.capacity()) * sizeof(std::uint32_t) +
           m_bounds.capacity() * sizeof(float) + m_header.parameters.capacity() +
           m_header.tuples.objects().size() *
               (sizeof(TupleObject) + sizeof(std::uint32_t));
}

} // namespace caustics::table
