// SPDX-License-Identifier: Apache-2.0
// Table serialization: the on-disk and on-wire byte format, written as a grammar.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "common/table/table.h"
#include "common/util/result.h"

namespace caustics::table {

// Serialized table, format version 1 (k_table_format_version). All integers are
// little-endian, floats are IEEE-754 binary32 in little-endian byte order, and nothing is
// padded or aligned.
//
//   table        := magic version header_size header arrays checksum
//   magic        := "CAUSTBL1"                       8 bytes, no terminator
//   version      := u32                              1
//   header_size  := u32                              byte length of `header`
//   header       := chain light receiver res key tuple_space parameters entry_count
//   chain        := u32                              0..5 = R, T, RR, RT, TR, TT
//   light        := u32                              light index in the scene
//   receiver     := u32                              receiver index in the scene
//   res          := u32                              1 .. k_max_table_res
//   key          := u8[16]                           cache key, opaque
//   tuple_space  := object_count:u32 (object:u32 triangle_count:u32)[object_count]
//                                                    object ids strictly increasing
//   parameters   := length:u32 u8[length]            bounding parameters, verbatim
//   entry_count  := u64                              n
//   arrays       := cell_offsets tuples tuples2 bounds
//   cell_offsets := u64[res * res + 1]               CSR, cell c = j * res + i
//   tuples       := u32[n]                           TupleSpace ids
//   tuples2      := u32[n] if chain is RR, RT, TR or TT, else nothing
//   bounds       := f32[n]                           >= 0, not NaN; +inf allowed
//   checksum     := u64                              XXH3-64, seed 0, of every byte
//                                                    before it (magic included)
//
// Readers check magic, then version, then sizes, then the checksum, then the table
// invariants (table.h `validate`). A newer version is rejected, not guessed at.

// Returns the bytes of `table` in the format above.
std::vector<std::uint8_t> serialize(const Table& table);

// Returns the table stored in `bytes`, or invalid_argument naming the problem: bad magic;
// an unsupported version ("table format version V is newer than this program's 1" or
// "unknown table format version V"); truncation or trailing bytes; checksum mismatch; an
// invalid header or table (offsets, tuple ids, bounds, cell order). Never reads outside
// `bytes` and allocates only sizes that `bytes` can back.
Result<Table> deserialize(std::span<const std::uint8_t> bytes);

} // namespace caustics::table
