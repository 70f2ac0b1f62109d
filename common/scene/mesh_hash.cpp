// SPDX-License-Identifier: Apache-2.0
// Mesh content hash: canonical little-endian bytes fed to XXH3-128.
#include "common/scene/mesh_hash.h"

#include <algorithm>
#include <bit>
#include <cstdio>
#include <cstring>

#define XXH_INLINE_ALL
#include <xxhash.h>

namespace caustics::scene {

namespace {

void append_u64(std::vector<std::uint8_t>& out, std::uint64_t v) {
    for (int k = 0; k < 8; ++k)
        out.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
}

// IEEE bits of x with -0.0 mapped to +0.0.
std::uint64_t canonical_bits(double x) {
    if (x == 0.0)
        x = 0.0;
    return std::bit_cast<std::uint64_t>(x);
}

}  // namespace

std::vector<std::uint8_t> canonical_mesh_bytes(const geometry::Mesh& mesh) {
    std::vector<std::uint8_t> out;
    out.reserve(k_mesh_hash_tag.size() + 9 + mesh.triangle_count() * 18 * 8);
    for (char c : k_mesh_hash_tag)
        out.push_back(static_cast<std::uint8_t>(c));
    out.push_back(0);
    append_u64(out, mesh.triangle_count());
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        for (int k = 0; k < 3; ++k) {
            const Vec3 p = mesh.position(t, k);
            for (int c = 0; c < 3; ++c)
                append_u64(out, canonical_bits(p[c]));
        }
        for (int k = 0; k < 3; ++k) {
            const Vec3 n = mesh.normal(t, k);
            for (int c = 0; c < 3; ++c)
                append_u64(out, canonical_bits(n[c]));
        }
    }
    return out;
}

MeshHash hash_mesh(const geometry::Mesh& mesh) {
    const std::vector<std::uint8_t> bytes = canonical_mesh_bytes(mesh);
    const XXH128_hash_t h = XXH3_128bits(bytes.data(), bytes.size());
    XXH128_canonical_t canonical;
    XXH128_canonicalFromHash(&canonical, h);
    MeshHash out;
    static_assert(sizeof(canonical.digest) == 16);
    std::memcpy(out.bytes.data(), canonical.digest, 16);
    return out;
}

std::string MeshHash::to_hex() const {
    static constexpr char k_digits[] = "0123456789abcdef";
    std::string s;
    s.reserve(32);
    for (std::uint8_t b : bytes) {
        s.push_back(k_digits[b >> 4]);
        s.push_back(k_digits[b & 15]);
    }
    return s;
}

std::optional<MeshHash> MeshHash::from_hex(std::string_view hex) {
    if (hex.size() != 32)
        return std::nullopt;
    auto nibble = [](char c) -> int {
        if (c >= '0' && c <= '9')
            return c - '0';
        if (c >= 'a' && c <= 'f')
            return c - 'a' + 10;
        if (c >= 'A' && c <= 'F')
            return c - 'A' + 10;
        return -1;
    };
    MeshHash h;
    for (std::size_t k = 0; k < 16; ++k) {
        const int hi = nibble(hex[2 * k]), lo = nibble(hex[2 * k + 1]);
        if (hi < 0 || lo < 0)
            return std::nullopt;
        h.bytes[k] = static_cast<std::uint8_t>(hi * 16 + lo);
    }
    return h;
}

std::string describe_hash_input(const geometry::Mesh& mesh, std::size_t max_triangles) {
    std::string s;
    s += "tag: \"" + std::string(k_mesh_hash_tag) + "\\0\"\n";
    s += "triangles: " + std::to_string(mesh.triangle_count()) + "\n";
    char buf[256];
    auto vec = [&](const Vec3& v) {
        std::snprintf(buf, sizeof buf, " (%.17g %.17g %.17g)", v.x == 0.0 ? 0.0 : v.x,
                      v.y == 0.0 ? 0.0 : v.y, v.z == 0.0 ? 0.0 : v.z);
        return std::string(buf);
    };
    const std::size_t shown = std::min(max_triangles, mesh.triangle_count());
    for (std::size_t t = 0; t < shown; ++t) {
        s += "triangle " + std::to_string(t) + ": p";
        for (int k = 0; k < 3; ++k)
            s += vec(mesh.position(t, k));
        s += " n";
        for (int k = 0; k < 3; ++k)
            s += vec(mesh.normal(t, k));
        s += "\n";
    }
    if (shown < mesh.triangle_count())
        s += "... " + std::to_string(mesh.triangle_count() - shown) + " more triangles\n";
    s += "xxh3-128: " + hash_mesh(mesh).to_hex() + "\n";
    return s;
}

}  // namespace caustics::scene
