// SPDX-License-Identifier: Apache-2.0
// The shared-secret token file of caustics-server --token-file, and of the clients'
// --token-file (caustics-cache, caustics-render): its first line, surrounding whitespace
// trimmed, at least 16 characters. Header-only so that the clients, which do not link
// caustics_server_lib, read it by the same rule.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "common/util/result.h"

namespace caustics::config {

// The shortest token accepted.
inline constexpr std::size_t k_min_token_chars = 16;

// Returns the token in the file at `path`. Fails io_error when the file cannot be read,
// invalid_argument when the token is shorter than k_min_token_chars.
inline Result<std::string> read_token_file(const std::filesystem::path& path) {
    std::error_code ec;  // a folder opens as an empty stream: say what it is
    if (std::filesystem::is_directory(path, ec))
        return fail(ErrorCode::io_error,
                    path.string() + ": cannot read the token file: it is a folder");
    std::ifstream in(path);
    if (!in)
        return fail(ErrorCode::io_error, path.string() + ": cannot read the token file");
    std::string line;
    std::getline(in, line);
    const auto first = line.find_first_not_of(" \t\r\n");
    const auto last = line.find_last_not_of(" \t\r\n");
    const std::string token =
        first == std::string::npos ? std::string() : line.substr(first, last - first + 1);
    if (token.size() < k_min_token_chars)
        return fail(ErrorCode::invalid_argument,
                    path.string() + ": the token must be at least 16 characters");
    return token;
}

}  // namespace caustics::config
