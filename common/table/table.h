// SPDX-License-Identifier: Apache-2.0
// Table: the finalized, immutable per-(light, receiver, chain) caustic sampling table.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/scene/effects.h"
#include "common/table/tuple_space.h"
#include "common/util/result.h"

namespace caustics::table {

using scene::Chain;

// Version of the in-memory layout and of the serialized form (table_io.h); it enters the
// cache key (DESIGN.md §2). Bump it whenever either changes.
inline constexpr std::uint32_t k_table_format_version = 1;
// Largest grid resolution: res * res cells must index with u32.
inline constexpr std::uint32_t k_max_table_res = 1u << 15;

// The 16-byte cache key of a table (e.g. XXH3-128 over the key fields), opaque here.
using TableKey = std::array<std::uint8_t, 16>;

// True for RR, RT, TR and TT: entries are pairs (tuple, tuple2).
bool is_two_bounce(Chain chain);

// What a table is for; everything but the entries.
struct TableHeader {
    Chain chain = Chain::R;
    std::uint32_t light = 0;    // light index in the scene
    std::uint32_t receiver = 0; // receiver index in the scene
    std::uint32_t res = 1;      // res x res cells over the receiver's (u, v)
    TupleSpace tuples;          // the ids entries refer to
    std::string parameters;     // bounding parameters (text or JSON), stored verbatim
    TableKey key{};             // cache key, computed by the caller

    friend bool operator==(const TableHeader&, const TableHeader&) = default;
};

// One entry: a tuple (a pair for two-bounce chains, else tuple2 == k_no_tuple) and its
// irradiance bound (CONTRACT.md "Table bound"; +inf = no finite bound, sample with P =
// 1).
struct TableEntry {
    std::uint32_t tuple = 0;
    std::uint32_t tuple2 = k_no_tuple;
    float bound = 0;

    friend bool operator==(const TableEntry&, const TableEntry&) = default;
};

// The entries of one cell, sorted by bound descending, ties by (tuple, tuple2) ascending.
class CellView {
  public:
    CellView(std::span<const std::uint32_t> tuples,
             std::span<const std::uint32_t> tuples2, std::span<const float> bounds)
        : m_tuples(tuples), m_tuples2(tuples2), m_bounds(bounds) {}

    std::size_t size() const { return m_bounds.size(); }
    bool empty() const { return m_bounds.empty(); }
    // Returns entry k (k < size(), DCHECKed by the spans).
    TableEntry operator[](std::size_t k) const {
        return TableEntry{m_tuples[k], m_tuples2.empty() ? k_no_tuple : m_tuples2[k],
                          m_bounds[k]};
    }
    std::span<const std::uint32_t> tuples() const { return m_tuples; }
    // Empty for one-bounce chains.
    std::span<const std::uint32_t> tuples2() const { return m_tuples2; }
    std::span<const float> bounds() const { return m_bounds; }

  private:
    std::span<const std::uint32_t> m_tuples;
    std::span<const std::uint32_t> m_tuples2;
    std::span<const float> m_bounds;
};

// The table, in CSR layout. Cell (i, j) covers u in [i/res, (i+1)/res), v in
// [j/res, (j+1)/res) (CONTRACT.md); its index is c = j * res + i (row-major, j = row),
// and its entries are k in [cell_offsets[c], cell_offsets[c + 1]) of the per-entry
// arrays `tuples`, `tuples2` (two-bounce chains only, else empty) and `bounds`.
class Table {
  public:
    // Returns the table, or invalid_argument naming the first broken invariant (see
    // validate). Used by the builder and by deserialize.
    static Result<Table> make(TableHeader header, std::vector<std::uint64_t> cell_offsets,
                              std::vector<std::uint32_t> tuples,
                              std::vector<std::uint32_t> tuples2,
                              std::vector<float> bounds);

    const TableHeader& header() const { return m_header; }
    std::uint32_t format_version() const { return k_table_format_version; }
    Chain chain() const { return m_header.chain; }
    std::uint32_t res() const { return m_header.res; }
    bool two_bounce() const { return is_two_bounce(m_header.chain); }

    // Returns the entries of cell (i, j); CHECKs i, j < res.
    CellView cell(std::uint32_t i, std::uint32_t j) const;
    // Returns the entry of `tuple` (and `tuple2`) in cell (i, j), or nullopt. Linear.
    std::optional<TableEntry> find(std::uint32_t i, std::uint32_t j, std::uint32_t tuple,
                                   std::uint32_t tuple2 = k_no_tuple) const;

    std::uint64_t entry_count() const { return m_bounds.size(); }
    std::uint64_t max_entries_per_cell() const { return m_max_entries_per_cell; }
    // Returns the heap and object bytes held (arrays, header strings, tuple space).
    std::size_t bytes() const;

    std::span<const std::uint64_t> cell_offsets() const { return m_cell_offsets; }
    std::span<const std::uint32_t> tuples() const { return m_tuples; }
    std::span<const std::uint32_t> tuples2() const { return m_tuples2; }
    std::span<const float> bounds() const { return m_bounds; }

  private:
    Table() = default;

    TableHeader m_header;
    std::vector<std::uint64_t> m_cell_offsets;
    std::vector<std::uint32_t> m_tuples;
    std::vector<std::uint32_t> m_tuples2;
    std::vector<float> m_bounds;
    std::uint64_t m_max_entries_per_cell = 0;
};

// Returns success when the parts form a valid table: 1 <= res <= k_max_table_res;
// cell_offsets has res * res + 1 values, starts at 0, never decreases and ends at the
// entry count; tuples/bounds have one value per entry and tuples2 too for two-bounce
// chains (else none); every tuple id is < header.tuples.size(); no bound is NaN or
// negative (-0 included); each cell is sorted as CellView says with no repeated
// (tuple, tuple2) among equal bounds. Else invalid_argument naming the cell or entry.
Result<void> validate(const TableHeader& header,
                      std::span<const std::uint64_t> cell_offsets,
                      std::span<const std::uint32_t> tuples,
                      std::span<const std::uint32_t> tuples2,
                      std::span<const float> bounds);

} // namespace caustics::table
