// SPDX-License-Identifier: Apache-2.0
// CSV export of tables: one formatted line per entry, written in blocks.
#include "common/table/table_csv.h"

#include <cmath>
#include <cstdio>
#include <string>

namespace caustics::table {

namespace {

// Appends one "object,triangle" (or "-1,-1") field pair.
void append_tuple(std::string& line, const TupleSpace& space, std::uint32_t id) {
    char buffer[32];
    int size = 0;
    if (id == k_no_tuple) {
        size = std::snprintf(buffer, sizeof(buffer), "-1,-1");
    } else {
        TupleRef ref = space.decode(id);
        size = std::snprintf(buffer, sizeof(buffer), "%u,%u", ref.object, ref.triangle);
    }
    line.append(buffer, static_cast<std::size_t>(size));
}

} // namespace

Result<void> write_csv(const Table& table, std::ostream& out, bool header) {
    if (header)
        out << k_csv_header << '\n';
    const TableHeader& h = table.header();
    const std::string chain(scene::chain_name(h.chain));
    std::string block;
    constexpr std::size_t k_block_bytes = 1 << 16;
    char buffer[64];
    for (std::uint32_t j = 0; j < h.res; ++j) {
        for (std::uint32_t i = 0; i < h.res; ++i) {
            CellView view = table.cell(i, j);
            for (std::size_t k = 0; k < view.size(); ++k) {
                TableEntry entry = view[k];
                block += chain;
                int size = std::snprintf(buffer, sizeof(buffer), ",%u,%u,%u,%u,", h.light,
                                         h.receiver, i, j);
                block.append(buffer, static_cast<std::size_t>(size));
                append_tuple(block, h.tuples, entry.tuple);
                block += ',';
                append_tuple(block, h.tuples, entry.tuple2);
                if (std::isinf(entry.bound))
                    size = std::snprintf(buffer, sizeof(buffer), ",inf\n");
                else
                    size = std::snprintf(buffer, sizeof(buffer), ",%.9g\n",
                                         static_cast<double>(entry.bound));
                block.append(buffer, static_cast<std::size_t>(size));
                if (block.size() >= k_block_bytes) {
                    out.write(block.data(), static_cast<std::streamsize>(block.size()));
                    block.clear();
                }
            }
        }
    }
    out.write(block.data(), static_cast<std::streamsize>(block.size()));
    if (!out)
        return fail(ErrorCode::io_error, "table csv: write failed");
    return {};
}

} // namespace caustics::table
