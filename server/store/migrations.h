// SPDX-License-Identifier: Apache-2.0
// Schema of the store's SQLite file and its forward-only migrations. The version lives in
// PRAGMA user_version: 0 = empty file, k_schema_version = what this program writes.
//
// Schema version 1 (all keys and hashes are 16-byte BLOBs; times are unix seconds):
//
//   meshes(hash PK, triangles, size, created_at)
//   mesh_data(hash PK -> meshes ON DELETE CASCADE, data)         canonical mesh bytes
//   tables(key PK, chain 0..5, light, receiver, res, params, producer, format_version,
//          entries, payload_bytes, checksum (XXH3-64 as a signed 64-bit integer),
//          compute_seconds, created_at, last_access)
//   payloads(key PK -> tables ON DELETE CASCADE, data)           table_io.h bytes
//   table_meshes(table_key -> tables ON DELETE CASCADE, position, mesh_hash)
//   jobs(key PK, state 1..4, spec, created_at, started_at, finished_at, progress,
//        attempts, error)
//   job_meshes(job_key -> jobs ON DELETE CASCADE, position, mesh_hash)
//   stats(id PK = Statistic id, value)
//
// Payloads and mesh bytes sit in their own tables so that metadata scans and
// last_access updates never read or rewrite the large blobs.
#pragma once

#include "common/util/result.h"
#include "server/store/sqlite_db.h"

namespace caustics::store {

// The schema version this program creates and reads.
inline constexpr int k_schema_version = 1;

// Returns the file's PRAGMA user_version. Fails io_error.
Result<int> read_schema_version(sqlite::Connection& connection);

// Checks that the file is a caustics store this program can use, WITHOUT writing:
// invalid_argument when its version is newer than k_schema_version ("... newer than this
// program's ...; the file was not changed") or when version is 0 but the file already
// holds other tables (not a caustics store). Returns the version found.
Result<int> check_schema_version(sqlite::Connection& connection);

// Migrates the file from its version to k_schema_version, one version per transaction
// (each step's DDL and its user_version bump commit together). Call after
// check_schema_version on a writable connection. Fails io_error.
Result<void> migrate(sqlite::Connection& connection);

} // namespace caustics::store
