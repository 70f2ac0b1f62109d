// SPDX-License-Identifier: Apache-2.0
#include "common/table/key_text.h"

#include "common/scene/mesh_hash.h"

namespace caustics::table {

std::string key_to_hex(const TableKey& key) {
    static constexpr char k_digits[] = "0123456789abcdef";
    std::string s;
    s.reserve(2 * key.size());
    for (std::uint8_t b : key) {
        s.push_back(k_digits[b >> 4]);
        s.push_back(k_digits[b & 15]);
    }
    return s;
}

std::optional<TableKey> key_from_hex(std::string_view hex) {
    // Same spelling as mesh hashes: 32 hex digits.
    const auto hash = scene::MeshHash::from_hex(hex);
    if (!hash)
        return std::nullopt;
    return hash->bytes;
}

std::string short_key(const TableKey& key) { return key_to_hex(key).substr(0, k_log_key_digits); }

}  // namespace caustics::table
