// SPDX-License-Identifier: Apache-2.0
#include "server/store/migrations.h"

#include <string>

namespace caustics::store {
namespace {

// k_migrations[v - 1] turns schema version v - 1 into v. Append only; never edit a step
// that has shipped (files in the field were migrated by it).
constexpr const char* k_migrations[] = {
    // 0 -> 1: the initial schema.
    R"sql(
CREATE TABLE meshes(
  hash BLOB PRIMARY KEY CHECK(length(hash) = 16),
  triangles INTEGER NOT NULL CHECK(triangles >= 0),
  size INTEGER NOT NULL CHECK(size >= 0),
  created_at INTEGER NOT NULL);
CREATE TABLE mesh_data(
  hash BLOB PRIMARY KEY REFERENCES meshes(hash) ON DELETE CASCADE,
  data BLOB NOT NULL);
CREATE TABLE tables(
  key BLOB PRIMARY KEY CHECK(length(key) = 16),
  chain INTEGER NOT NULL CHECK(chain BETWEEN 0 AND 5),
  light INTEGER NOT NULL,
  receiver INTEGER NOT NULL,
  res INTEGER NOT NULL,
  params TEXT NOT NULL,
  producer TEXT NOT NULL,
  format_version INTEGER NOT NULL,
  entries INTEGER NOT NULL,
  payload_bytes INTEGER NOT NULL,
  checksum INTEGER NOT NULL,
  compute_seconds REAL NOT NULL,
  created_at INTEGER NOT NULL,
  last_access INTEGER NOT NULL);
CREATE INDEX tables_by_last_access ON tables(last_access);
CREATE TABLE payloads(
  key BLOB PRIMARY KEY REFERENCES tables(key) ON DELETE CASCADE,
  data BLOB NOT NULL);
CREATE TABLE table_meshes(
  table_key BLOB NOT NULL REFERENCES tables(key) ON DELETE CASCADE,
  position INTEGER NOT NULL,
  mesh_hash BLOB NOT NULL CHECK(length(mesh_hash) = 16),
  PRIMARY KEY(table_key, position));
CREATE INDEX table_meshes_by_mesh ON table_meshes(mesh_hash);
CREATE TABLE jobs(
  key BLOB PRIMARY KEY CHECK(length(key) = 16),
  state INTEGER NOT NULL CHECK(state BETWEEN 1 AND 4),
  spec BLOB NOT NULL,
  created_at INTEGER NOT NULL,
  started_at INTEGER NOT NULL,
  finished_at INTEGER NOT NULL,
  progress REAL NOT NULL,
  attempts INTEGER NOT NULL,
  error TEXT NOT NULL);
CREATE INDEX jobs_by_state ON jobs(state, created_at);
CREATE TABLE job_meshes(
  job_key BLOB NOT NULL REFERENCES jobs(key) ON DELETE CASCADE,
  position INTEGER NOT NULL,
  mesh_hash BLOB NOT NULL CHECK(length(mesh_hash) = 16),
  PRIMARY KEY(job_key, position));
CREATE INDEX job_meshes_by_mesh ON job_meshes(mesh_hash);
CREATE TABLE stats(
  id INTEGER PRIMARY KEY,
  value INTEGER NOT NULL);
)sql",
};

constexpr int k_migration_count = static_cast<int>(sizeof k_migrations / sizeof *k_migrations);
static_assert(k_migration_count == k_schema_version,
              "one migration step per schema version");

}  // namespace

Result<int> read_schema_version(sqlite::Connection& connection) {
    CAUSTICS_TRY_ASSIGN(auto stmt, connection.prepare("PRAGMA user_version"));
    CAUSTICS_TRY_ASSIGN(const bool row, stmt.step());
    if (!row)
        return fail(ErrorCode::io_error,
                    connection.path().string() + ": PRAGMA user_version returned no row");
    return static_cast<int>(stmt.column_int(0));
}

Result<int> check_schema_version(sqlite::Connection& connection) {
    CAUSTICS_TRY_ASSIGN(const int version, read_schema_version(connection));
    const std::string path = connection.path().string();
    if (version > k_schema_version)
        return fail(ErrorCode::invalid_argument,
                    path + ": store schema version " + std::to_string(version) +
                        " is newer than this program's " +
                        std::to_string(k_schema_version) +
                        "; use a newer caustics (the file was not changed)");
    if (version < 0)
        return fail(ErrorCode::invalid_argument,
                    path + ": store schema version " + std::to_string(version) +
                        " is not a caustics store version (the file was not changed)");
    if (version == 0) {
        CAUSTICS_TRY_ASSIGN(auto stmt, connection.prepare(
                                           "SELECT count(*) FROM sqlite_schema"));
        CAUSTICS_TRY_ASSIGN(const bool row, stmt.step());
        if (row && stmt.column_int(0) != 0)
            return fail(ErrorCode::invalid_argument,
                        path + ": not a caustics store (it holds other tables and no "
                               "schema version; the file was not changed)");
    }
    return version;
}

Result<void> migrate(sqlite::Connection& connection) {
    CAUSTICS_TRY_ASSIGN(int version, check_schema_version(connection));
    while (version < k_schema_version) {
        CAUSTICS_TRY_ASSIGN(auto txn, sqlite::Transaction::begin(
                                          connection, sqlite::Transaction::Kind::write));
        // Re-read under the write lock: another process may have migrated meanwhile.
        CAUSTICS_TRY_ASSIGN(const int now, check_schema_version(connection));
        if (now != version) {
            CAUSTICS_TRY(txn.commit());
            version = now;
            continue;
        }
        CAUSTICS_TRY(connection.exec(k_migrations[version]));
        const std::string bump = "PRAGMA user_version = " + std::to_string(version + 1);
        CAUSTICS_TRY(connection.exec(bump.c_str()));
        CAUSTICS_TRY(txn.commit());
        ++version;
    }
    return {};
}

} // namespace caustics::store
