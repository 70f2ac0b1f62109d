// SPDX-License-Identifier: Apache-2.0
#include "server/jobs/mesh_codec.h"

#include <bit>
#include <cmath>
#include <string>

#include "common/scene/coordinate_limit.h"
#include "common/scene/mesh_hash.h"

namespace caustics::jobs {
namespace {

constexpr std::size_t k_header_bytes = scene::k_mesh_hash_tag.size() + 1 + 8;
constexpr std::size_t k_triangle_bytes = 18 * 8;

std::uint64_t read_u64(const std::uint8_t* p) {
    std::uint64_t v = 0;
    for (int k = 0; k < 8; ++k)
        v |= static_cast<std::uint64_t>(p[k]) << (8 * k);
    return v;
}

}  // namespace

Result<geometry::Mesh> decode_canonical_mesh(std::span<const std::uint8_t> bytes) {
    if (bytes.size() < k_header_bytes)
        return fail(ErrorCode::invalid_argument,
                    "mesh: " + std::to_string(bytes.size()) +
                        " bytes is shorter than the canonical header");
    for (std::size_t k = 0; k < scene::k_mesh_hash_tag.size(); ++k)
        if (bytes[k] != static_cast<std::uint8_t>(scene::k_mesh_hash_tag[k]))
            return fail(ErrorCode::invalid_argument, "mesh: bad tag (not caustics-mesh/1)");
    if (bytes[scene::k_mesh_hash_tag.size()] != 0)
        return fail(ErrorCode::invalid_argument, "mesh: bad tag terminator");
    const std::uint64_t count = read_u64(bytes.data() + k_header_bytes - 8);
    const std::uint64_t body = bytes.size() - k_header_bytes;
    if (body % k_triangle_bytes != 0 || body / k_triangle_bytes != count)
        return fail(ErrorCode::invalid_argument,
                    "mesh: header says " + std::to_string(count) + " triangles but " +
                        std::to_string(body) + " bytes of triangle data follow (" +
                        std::to_string(k_triangle_bytes) + " per triangle)");
    if (count > std::uint64_t{0xFFFFFFFFu} / 3)
        return fail(ErrorCode::invalid_argument,
                    "mesh: " + std::to_string(count) + " triangles exceed the u32 index range");
    geometry::Mesh mesh;
    const auto n = static_cast<std::size_t>(count);
    mesh.positions.reserve(3 * n);
    mesh.triangles.reserve(n);
    mesh.corner_normals.reserve(n);
    const std::uint8_t* p = bytes.data() + k_header_bytes;
    // Reads the next three doubles, in order.
    const auto next_vec = [&p] {
        Vec3 v;
        for (int k = 0; k < 3; ++k, p += 8)
            v[k] = std::bit_cast<double>(read_u64(p));
        return v;
    };
    for (std::size_t t = 0; t < n; ++t) {
        std::array<std::uint32_t, 3> tri{};
        for (int c = 0; c < 3; ++c) {
            const Vec3 v = next_vec();
            if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
                return fail(ErrorCode::invalid_argument,
                            "mesh: triangle " + std::to_string(t) + " corner " +
                                std::to_string(c) + ": position is not finite");
            if (!scene::within_coordinate_limit(v))
                return fail(ErrorCode::invalid_argument,
                            "mesh: triangle " + std::to_string(t) + " corner " +
                                std::to_string(c) + ": position " +
                                scene::coordinate_limit_message());
            tri[static_cast<std::size_t>(c)] = static_cast<std::uint32_t>(mesh.positions.size());
            mesh.positions.push_back(v);
        }
        std::array<Vec3, 3> normals{};
        for (int c = 0; c < 3; ++c) {
            const Vec3 v = next_vec();
            const double len2 = v.x * v.x + v.y * v.y + v.z * v.z;
            if (!std::isfinite(len2) || (len2 != 0.0 && std::abs(std::sqrt(len2) - 1.0) > 1e-6))
                return fail(ErrorCode::invalid_argument,
                            "mesh: triangle " + std::to_string(t) + " corner " +
                                std::to_string(c) + ": normal is neither zero nor unit");
            normals[static_cast<std::size_t>(c)] = v;
        }
        mesh.triangles.push_back(tri);
        mesh.corner_normals.push_back(normals);
    }
    geometry::update_degenerate_flags(mesh);
    return mesh;
}

}  // namespace caustics::jobs
