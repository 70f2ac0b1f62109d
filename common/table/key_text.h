// SPDX-License-Identifier: Apache-2.0
// The one spelling of a table key in text: 32 lowercase hex digits in listings, JSON and
// error messages, and its first k_log_key_digits digits in every log line of the worker
// and the server (so a key seen in one log is found in the other; `caustics-cache show`
// accepts it as a key prefix).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "common/table/table.h"

namespace caustics::table {

inline constexpr std::size_t k_log_key_digits = 12;

// Returns the 32 lowercase hex digits of `key`.
std::string key_to_hex(const TableKey& key);
// Returns the key spelled by 32 hex digits (either case), or nullopt if malformed.
std::optional<TableKey> key_from_hex(std::string_view hex);
// Returns the first k_log_key_digits hex digits of `key`, for log lines.
std::string short_key(const TableKey& key);

}  // namespace caustics::table
