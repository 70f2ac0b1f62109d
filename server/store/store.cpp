// SPDX-License-Identifier: Apache-2.0
// Store helpers that need no database: hex keys, the canonical mesh grammar, names.
#include "server/store/store.h"

#include <cstring>

namespace caustics::store {

Result<std::uint64_t> canonical_mesh_triangles(std::span<const std::uint8_t> bytes) {
    // mesh_hash_input := tag NUL count:u64 (18 x f64)[count]  (common/scene/mesh_hash.h)
    constexpr std::size_t k_tag = scene::k_mesh_hash_tag.size() + 1;  // with the NUL
    constexpr std::size_t k_triangle_bytes = 18 * 8;
    if (bytes.size() < k_tag + 8 ||
        std::memcmp(bytes.data(), scene::k_mesh_hash_tag.data(), k_tag - 1) != 0 ||
        bytes[k_tag - 1] != 0)
        return fail(ErrorCode::invalid_argument,
                    "mesh bytes do not start with the canonical tag \"" +
                        std::string(scene::k_mesh_hash_tag) + "\\0\"");
    std::uint64_t count = 0;
    for (std::size_t b = 0; b < 8; ++b)
        count |= std::uint64_t{bytes[k_tag + b]} << (8 * b);
    const std::uint64_t body = bytes.size() - k_tag - 8;
    if (count > body / k_triangle_bytes || body != count * k_triangle_bytes)
        return fail(ErrorCode::invalid_argument,
                    "mesh bytes: " + std::to_string(bytes.size()) +
                        " bytes do not match the triangle count " + std::to_string(count));
    return count;
}

TableRecord make_table_record(const table::Table& table, std::vector<MeshHash> mesh_hashes,
                              std::string producer, double compute_seconds) {
    TableRecord record;
    const table::TableHeader& header = table.header();
    record.key = header.key;
    record.mesh_hashes = std::move(mesh_hashes);
    record.chain = header.chain;
    record.light = header.light;
    record.receiver = header.receiver;
    record.res = header.res;
    record.params = header.parameters;
    record.producer = std::move(producer);
    record.compute_seconds = compute_seconds;
    return record;
}

std::string_view verify_status_name(VerifyStatus status) {
    switch (status) {
    case VerifyStatus::ok: return "ok";
    case VerifyStatus::missing: return "missing";
    case VerifyStatus::size_mismatch: return "size_mismatch";
    case VerifyStatus::checksum_mismatch: return "checksum_mismatch";
    case VerifyStatus::format_newer: return "format_newer";
    case VerifyStatus::undecodable: return "undecodable";
    case VerifyStatus::header_mismatch: return "header_mismatch";
    }
    return "unknown";
}

std::string_view job_state_name(JobState state) {
    switch (state) {
    case JobState::queued: return "queued";
    case JobState::running: return "running";
    case JobState::complete: return "complete";
    case JobState::failed: return "failed";
    }
    return "unknown";
}

} // namespace caustics::store
