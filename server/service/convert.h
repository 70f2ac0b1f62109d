// SPDX-License-Identifier: Apache-2.0
// Conversions between caustics.v1 messages and domain types (no logic beyond checking
// the shape of what arrives: byte lengths, enum values, required sub-messages).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "caustics/v1/cache_service.pb.h"
#include "common/scene/mesh_hash.h"
#include "common/table/table.h"
#include "common/util/result.h"
#include "server/jobs/plan_json.h"
#include "server/jobs/scheduler.h"
#include "server/store/store.h"

namespace caustics::service {

// StreamTable band size: 1 MiB of serialized table per message (gRPC's default limit is
// 4 MiB).
inline constexpr std::uint32_t k_band_bytes = 1u << 20;

// Returns the key in 16 raw bytes, or invalid_argument naming `field`.
Result<table::TableKey> key_from_bytes(const std::string& bytes, std::string_view field);
// Returns the 16 raw bytes of `key`.
std::string key_bytes(const table::TableKey& key);
// Returns the mesh hash in 16 raw bytes, or invalid_argument naming `field`.
Result<scene::MeshHash> mesh_hash_from_bytes(const std::string& bytes, std::string_view field);
// Returns the 16 raw bytes of `hash`.
std::string mesh_hash_bytes(const scene::MeshHash& hash);

// Returns the proto enum of `chain`.
v1::Chain chain_to_proto(scene::Chain chain);
// Returns the chain, or invalid_argument for CHAIN_UNSPECIFIED or an unknown value.
Result<scene::Chain> chain_from_proto(v1::Chain chain);

// Returns the slice a PrecomputeSpec describes, or invalid_argument naming a missing
// sub-message, a mesh hash that is not 16 bytes, a material that is not set, or a value
// outside its type (grid resolution above INT_MAX). Ranges are checked later by
// jobs::validate_slice.
Result<jobs::SliceSpec> slice_from_proto(const v1::PrecomputeSpec& spec);
// Writes `slice` into `out` (what a worker sends).
void slice_to_proto(const jobs::SliceSpec& slice, v1::PrecomputeSpec* out);

// Writes a stored mesh row and the keys of the tables using it into `out`.
void mesh_to_info(const store::MeshRecord& mesh, const std::vector<table::TableKey>& tables,
                  v1::MeshInfo* out);

// Writes a stored table row into `out` with state COMPLETE, sizes and band layout.
void record_to_info(const store::TableRecord& record, v1::TableInfo* out);

// Returns the proto enum of `phase`.
v1::JobState phase_to_proto(jobs::JobPhase phase);
// Writes a job snapshot into `out`.
void status_to_progress(const jobs::JobStatus& status, v1::JobProgress* out);

// Returns ceil(bytes / k_band_bytes), at least 1.
std::uint32_t band_count(std::uint64_t bytes);

}  // namespace caustics::service
