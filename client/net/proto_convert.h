// SPDX-License-Identifier: Apache-2.0
// Domain <-> caustics.v1 message conversions of the worker's replies (internal to
// client/net: only .cpp files include it, so that the generated headers stay out of
// public headers). Keys, hashes, chains and table plans use the codec the server uses
// (proto/codec/plan_codec.h).
#pragma once

#include <optional>
#include <string>

#include <grpcpp/support/status.h>

#include "caustics/v1/cache_service.pb.h"
#include "client/net/cache_client.h"
#include "proto/codec/plan_codec.h"

namespace caustics::net {

// Returns the state of a caustics.v1.TableState (UNSPECIFIED and unknown values: absent).
RemoteTableState state_from_proto(v1::TableState state);

// Returns the persistent counters of a GetStats answer (hits ... table_bytes).
ServerStats server_stats_from_proto(const v1::GetStatsResponse& reply);

// Returns the name of a gRPC status code, e.g. "UNAVAILABLE".
std::string status_code_name(grpc::StatusCode code);

}  // namespace caustics::net
