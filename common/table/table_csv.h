// SPDX-License-Identifier: Apache-2.0
// CSV export of tables, in the columns of `caustics-bounds --csv` (CONTRACT.md).
#pragma once

#include <ostream>
#include <span>

#include "common/table/table.h"
#include "common/util/result.h"

namespace caustics::table {

// The header line (without newline) of every table CSV; columns never change order, new
// ones only go at the end (CONTRACT.md).
inline constexpr const char* k_csv_header =
    "chain,light,receiver,i,j,object,triangle,object2,triangle2,bound";

// CSV text, one line per entry, '\n' line ends:
//   line     := chain ',' light ',' receiver ',' i ',' j ',' object ',' triangle ','
//               object2 ',' triangle2 ',' bound
//   chain    := "R" | "T" | "RR" | "RT" | "TR" | "TT"
//   object, triangle   := decimal ids of the (first) tuple, decoded by the TupleSpace
//   object2, triangle2 := the second tuple, or "-1" for one-bounce chains
//   bound    := printf "%.9g" of the stored float (round-trips exactly), or "inf"
// Row order: cells by increasing index j * res + i (j outer, i inner, as stored), then
// each cell's entries in stored order (bound descending, then tuple ids ascending).

// Writes the rows of `table` to `out`, preceded by the header line when `header`.
// Returns io_error when the stream fails.
Result<void> write_csv(const Table& table, std::ostream& out, bool header);

// Writes the header line once, then the rows of every table in the given order (e.g. all
// tables of a scene into one `caustics-bounds` CSV). Returns io_error on stream failure.
inline Result<void> write_csv(std::span<const Table* const> tables, std::ostream& out) {
    out << k_csv_header << '\n';
    for (const Table* table : tables)
        CAUSTICS_TRY(write_csv(*table, out, false));
    if (!out)
        return fail(ErrorCode::io_error, "table csv: write failed");
    return {};
}

} // namespace caustics::table
