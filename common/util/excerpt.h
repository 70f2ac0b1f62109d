// SPDX-License-Identifier: Apache-2.0
// excerpt: the only form in which error messages quote user text (a JSON string, an OBJ
// token, a flag value). Issue 14, defect 10: a 50 MB string or the bytes of a binary file
// must not reach the terminal whole or raw.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace caustics {

// Most characters excerpt keeps: of quoted text, and of a file path (paths are longer
// but are what names the file).
inline constexpr std::size_t k_excerpt_chars = 60;
inline constexpr std::size_t k_excerpt_path_chars = 300;

// Returns `text` safe to print: control characters (C0, DEL, C1), bytes of invalid UTF-8
// and backslashes escaped as \xNN; cut after `max_chars` characters with
// "... (N bytes)" appended when longer. Valid UTF-8 letters are kept.
std::string excerpt(std::string_view text, std::size_t max_chars = k_excerpt_chars);

}  // namespace caustics
