// SPDX-License-Identifier: Apache-2.0
// Seeded adversarial cases for every RPC of caustics.v1.CacheService (server_fuzz_test):
// each case builds one malformed or hostile call (random bytes in bytes fields, wrong key
// and hash lengths, oversized fields and messages, huge repeated fields, mutated specs,
// truncated and cancelled streams, raw garbage instead of a message, calls out of order),
// runs it against a real server and judges the answer: never UNKNOWN (a handler threw) and
// never a status the RPC's contract does not allow; a failure carries a message; what an
// OK answer says is checked where the case knows the truth (reference table bytes,
// uploaded meshes, the key of the unmutated spec).
#pragma once

#include <cstdint>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <grpcpp/generic/generic_stub.h>

#include "tests/integration/server_harness.h"

namespace caustics::testing {

// What the cases know about the server's content (read-only while cases run).
struct FuzzWorld {
    v1::PrecomputeSpec spec;          // a valid spec (mesh uploaded at start)
    std::string key;                  // its table key
    std::vector<std::uint8_t> table;  // its serialized table (the reference)
    std::string mesh_hash;            // the spec's mesh hash (16 bytes)
    std::vector<std::uint8_t> mesh;   // that mesh's canonical bytes
    std::uint64_t max_message_bytes = 0;  // the server's --max-message-bytes
};

// One judged call.
struct FuzzVerdict {
    std::string name;          // what was sent (for the failure message)
    grpc::Status status;       // what came back
    std::string problem;       // empty when the answer is acceptable
};

using FuzzRng = std::mt19937_64;

// Runs one random case on `stub` / `generic` (the same server) and judges it.
FuzzVerdict run_fuzz_case(Stub& stub, grpc::GenericStub& generic, const FuzzWorld& world,
                          FuzzRng& rng);

// Returns random bytes of length `n`.
std::string random_bytes(FuzzRng& rng, std::size_t n);

// Sends `messages` as raw bytes on `method` ("/caustics.v1.CacheService/X"); when
// `cancel_after_reads` >= 0 the call is cancelled after that many reads (0: right after
// the writes, without half-closing: a truncated stream). Hang guard: a 5 s deadline.
// Returns the final status.
grpc::Status raw_call(grpc::GenericStub& generic, const std::string& method,
                      const std::vector<std::string>& messages, int cancel_after_reads = -1);

}  // namespace caustics::testing
