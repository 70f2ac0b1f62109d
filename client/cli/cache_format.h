// SPDX-License-Identifier: Apache-2.0
// Text helpers of `caustics-cache`: durations, sizes, ages and times for humans.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace caustics::cli {

// Returns the seconds of a duration such as "30d", "12h", "90m", "45s", "2w" or a sum
// of such terms ("1d12h"): number := digits, unit := s | m | h | d | w. Returns nullopt
// for anything else (no unit, empty, a negative value, overflow past ~290 years).
std::optional<std::int64_t> parse_duration(std::string_view text);

// Returns bytes with a binary unit and one decimal: "512 B", "1.5 KiB", "20.0 MiB".
std::string format_bytes(std::uint64_t bytes);

// Returns a short age for `seconds` ago: "45s", "12m", "5h", "3d" (negative: "0s").
std::string format_age(std::int64_t seconds);

// Returns "YYYY-MM-DD HH:MM:SS UTC" for unix seconds.
std::string format_time(std::int64_t unix_seconds);

// Returns the current unix time in seconds.
std::int64_t unix_now();

} // namespace caustics::cli
