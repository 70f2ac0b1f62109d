// SPDX-License-Identifier: Apache-2.0
// Checks of a stored table payload against its row (no SQLite): the fixed header prefix
// of the table_io.h grammar, and the full verification behind get_table/verify_table.
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "common/table/table.h"
#include "common/util/result.h"
#include "server/store/store.h"

namespace caustics::store {

// The leading fields of a serialized table (common/table/table_io.h grammar).
struct PayloadHeader {
    std::uint32_t format_version = 0;
    std::uint32_t chain = 0;
    std::uint32_t light = 0;
    std::uint32_t receiver = 0;
    std::uint32_t res = 0;
    TableKey key{};
    std::uint64_t entries = 0;
};

// Returns the header fields of `payload`, reading only its prefix (magic, version,
// header_size, header). Fails invalid_argument on bad magic or a truncated header; does
// not check the checksum or the arrays. A newer format version is returned, not refused.
Result<PayloadHeader> read_payload_header(std::span<const std::uint8_t> payload);

// Returns XXH3-64 (seed 0) of `bytes`: the row checksum of a payload.
std::uint64_t payload_checksum(std::span<const std::uint8_t> bytes);

// Checks `payload` against `row` without decoding it: row format version, size, the
// XXH3-64 checksum and the payload's format version. Returns the verdict.
VerifyResult check_payload_integrity(const TableRecord& row,
                                     std::span<const std::uint8_t> payload);

// Checks `payload` against `row`: check_payload_integrity, then a full decode
// (table_io deserialize: magic, sizes, its own checksum, table invariants) and the
// decoded header against the row. Returns the verdict, and the table when ok and
// `decoded` is given.
VerifyResult check_payload(const TableRecord& row, std::span<const std::uint8_t> payload,
                           std::optional<table::Table>* decoded);

} // namespace caustics::store
