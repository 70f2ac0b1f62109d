// SPDX-License-Identifier: Apache-2.0
// The one caustics.v1 <-> domain codec of the worker and the server (caustics_proto_codec,
// linked by both): table keys and mesh hashes as `bytes`, chains, and the TablePlan of a
// table as a PrecomputeSpec. Bounding parameters are coded field by field through
// bounds::for_each_bound_param and protobuf reflection (the proto field of the same
// name), so a new parameter needs no change here. Checks only the shape of what
// arrives (byte lengths, enum values, required sub-messages); ranges are
// bounds::validate_plan's. Include it from .cpp files only (it pulls in generated code).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "caustics/v1/cache_service.pb.h"
#include "common/bounds/table_plan.h"
#include "common/scene/mesh_hash.h"
#include "common/table/table.h"
#include "common/util/result.h"

namespace caustics::codec {

// Returns the 16 key bytes as a protobuf `bytes` value.
std::string key_bytes(const table::TableKey& key);
// Returns the key of a 16-byte `bytes` value, or invalid_argument naming `field`.
Result<table::TableKey> key_from_bytes(const std::string& bytes, std::string_view field);

// Returns the 16 hash bytes as a protobuf `bytes` value.
std::string mesh_hash_bytes(const scene::MeshHash& hash);
// Returns the hash of a 16-byte `bytes` value, or invalid_argument naming `field`.
Result<scene::MeshHash> mesh_hash_from_bytes(const std::string& bytes, std::string_view field);

// Returns the proto enum of `chain` (CHAIN_R = 1 ... CHAIN_TT = 6: canonical order + 1).
v1::Chain chain_to_proto(scene::Chain chain);
// Returns the chain, or invalid_argument "<what>: chain: ..." for CHAIN_UNSPECIFIED or an
// unknown value.
Result<scene::Chain> chain_from_proto(v1::Chain chain, std::string_view what = "precompute spec");

// Writes `plan` into `out` (cleared first; every field; the key is not part of it).
void plan_to_proto(const bounds::TablePlan& plan, v1::PrecomputeSpec* out);
// Returns the plan a PrecomputeSpec describes, key unset, or invalid_argument naming a
// missing sub-message, a mesh hash that is not 16 bytes, a material that is not set, or a
// value outside its type (grid resolution above INT_MAX).
Result<bounds::TablePlan> plan_from_proto(const v1::PrecomputeSpec& spec);

// Writes `params` into `out` (every field of for_each_bound_param).
void params_to_proto(const bounds::BoundParams& params, v1::BoundingParams* out);
// Returns the parameters of `in`.
bounds::BoundParams params_from_proto(const v1::BoundingParams& in);
// Returns what differs between for_each_bound_param and caustics.v1.BoundingParams: a
// parameter the message lacks or holds with another type, a message field that is no
// parameter (empty when the two lists agree; a unit test checks it).
std::vector<std::string> params_proto_mismatches();

}  // namespace caustics::codec
