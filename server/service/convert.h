// SPDX-License-Identifier: Apache-2.0
// Conversions between caustics.v1 messages and the server's domain types (store rows,
// job snapshots; no logic beyond checking the shape of what arrives). Keys, hashes,
// chains and table plans are proto/codec/plan_codec.h's, shared with the worker.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "caustics/v1/cache_service.pb.h"
#include "common/scene/mesh_hash.h"
#include "common/table/table.h"
#include "common/util/result.h"
#include "proto/codec/plan_codec.h"
#include "server/jobs/scheduler.h"
#include "server/store/store.h"

namespace caustics::service {

// StreamTable band size: 1 MiB of serialized table per message (gRPC's default limit is
// 4 MiB).
inline constexpr std::uint32_t k_band_bytes = 1u << 20;

// Keys, mesh hashes, chains and plans: the codec the worker uses too.
using codec::chain_from_proto;
using codec::chain_to_proto;
using codec::key_bytes;
using codec::key_from_bytes;
using codec::mesh_hash_bytes;
using codec::mesh_hash_from_bytes;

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
