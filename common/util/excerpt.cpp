// SPDX-License-Identifier: Apache-2.0
#include "common/util/excerpt.h"

#include <cstdint>

namespace caustics {
namespace {

// Returns the length (2-4) of the valid UTF-8 sequence of a printable character
// (U+00A0 and above, no surrogates, no overlong forms) at text[at], or 0.
std::size_t printable_utf8_length(std::string_view text, std::size_t at) {
    const auto byte = [&](std::size_t k) { return static_cast<std::uint8_t>(text[k]); };
    const std::uint8_t lead = byte(at);
    std::size_t length = 0;
    std::uint32_t code = 0;
    if (lead >= 0xC2 && lead <= 0xDF) {
        length = 2;
        code = lead & 0x1Fu;
    } else if (lead >= 0xE0 && lead <= 0xEF) {
        length = 3;
        code = lead & 0x0Fu;
    } else if (lead >= 0xF0 && lead <= 0xF4) {
        length = 4;
        code = lead & 0x07u;
    } else {
        return 0;
    }
    if (at + length > text.size())
        return 0;
    for (std::size_t k = 1; k < length; ++k) {
        if ((byte(at + k) & 0xC0u) != 0x80u)
            return 0;
        code = (code << 6) | (byte(at + k) & 0x3Fu);
    }
    const std::uint32_t smallest[] = {0, 0, 0x80, 0x800, 0x10000};
    if (code < smallest[length] || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF) ||
        code < 0xA0)  // overlong, out of range, a surrogate, or a C1 control
        return 0;
    return length;
}

}  // namespace

std::string excerpt(std::string_view text, std::size_t max_chars) {
    static constexpr char k_hex[] = "0123456789abcdef";
    std::string out;
    std::size_t chars = 0, at = 0;
    while (at < text.size() && chars < max_chars) {
        const auto byte = static_cast<std::uint8_t>(text[at]);
        if (byte >= 0x20 && byte < 0x7F && byte != '\\') {
            out.push_back(static_cast<char>(byte));
            ++at;
        } else if (const std::size_t n = byte >= 0x80 ? printable_utf8_length(text, at) : 0) {
            out.append(text.substr(at, n));
            at += n;
        } else {
            out += "\\x";
            out.push_back(k_hex[byte >> 4]);
            out.push_back(k_hex[byte & 15]);
            ++at;
        }
        ++chars;
    }
    if (at < text.size())
        out += "... (" + std::to_string(text.size()) + " bytes)";
    return out;
}

}  // namespace caustics
