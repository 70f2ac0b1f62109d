// SPDX-License-Identifier: Apache-2.0
// Thin RAII layer over the SQLite C API for the store: a connection with a prepared
// statement cache, borrowed statements that reset themselves, and transactions that roll
// back unless committed. Internal to server/store (the only SQLite user).
#pragma once

#include <sqlite3.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>

#include "common/util/result.h"

namespace caustics::store::sqlite {

class Statement;

// One sqlite3 connection. Not thread-safe: one thread uses it at a time.
class Connection {
  public:
    // Opens `path`. read_only: SQLITE_OPEN_READONLY; else read-write, created when
    // `create`. immutable (read_only only): the URI parameter immutable=1 — no locks, no
    // -wal/-shm files opened or created, so a file the user may not write opens; only
    // for a file no process writes meanwhile. Sets busy_timeout and foreign_keys=ON.
    // Fails io_error (not_found when the file is missing and may not be created).
    static Result<std::unique_ptr<Connection>> open(const std::filesystem::path& path,
                                                    bool read_only, bool create,
                                                    int busy_timeout_ms,
                                                    bool immutable = false);
    ~Connection();
    Connection(const Connection&) = delete;
    Connection& operator=(const Connection&) = delete;

    // Runs one or more statements that return no rows we need. Fails io_error.
    Result<void> exec(const char* sql);
    // Returns the cached prepared statement for `sql` (prepared on first use), reset and
    // with cleared bindings when the returned handle dies. The cache is keyed by the
    // pointer, so `sql` must be a string literal (static storage), and one statement may
    // not be borrowed twice at once. Fails io_error on bad SQL.
    Result<Statement> prepare(const char* sql);
    // Returns an io_error "<what>: <sqlite message> (<code name>)" for the last failure.
    Error error(std::string_view what, int rc) const;
    // Returns the number of rows changed by the last INSERT/UPDATE/DELETE.
    std::int64_t changes() const;
    // Returns the largest string or BLOB the connection stores (SQLITE_LIMIT_LENGTH).
    std::int64_t max_blob_bytes() const { return sqlite3_limit(m_db, SQLITE_LIMIT_LENGTH, -1); }
    sqlite3* handle() const { return m_db; }
    const std::filesystem::path& path() const { return m_path; }

  private:
    Connection(sqlite3* db, std::filesystem::path path) : m_db(db), m_path(std::move(path)) {}
    sqlite3* m_db;
    std::filesystem::path m_path;
    std::unordered_map<const char*, sqlite3_stmt*> m_cache;  // keyed by SQL literal
};

// A borrowed, cached statement. Bind parameters are 1-based; columns 0-based.
class Statement {
  public:
    Statement(const Connection* connection, sqlite3_stmt* stmt)
        : m_connection(connection), m_stmt(stmt) {}
    Statement(Statement&& other) noexcept;
    Statement& operator=(Statement&&) = delete;
    ~Statement();

    Statement& bind(int index, std::int64_t value);
    Statement& bind(int index, double value);
    Statement& bind_text(int index, std::string_view text);
    Statement& bind_blob(int index, std::span<const std::uint8_t> bytes);
    template <std::size_t N>
    Statement& bind_blob(int index, const std::array<std::uint8_t, N>& bytes) {
        return bind_blob(index, std::span<const std::uint8_t>(bytes.data(), N));
    }

    // Returns true when a row is available, false when done. A failed bind (e.g.
    // SQLITE_TOOBIG) or step fails io_error.
    Result<bool> step();
    // Steps to completion, ignoring rows.
    Result<void> run();

    std::int64_t column_int(int column) const;
    double column_double(int column) const;
    std::string column_text(int column) const;
    // Valid until the next step or the statement's death.
    std::span<const std::uint8_t> column_blob(int column) const;
    // Returns the 16-byte blob of `column`, or zeros when its length is not 16.
    std::array<std::uint8_t, 16> column_hash(int column) const;

  private:
    const Connection* m_connection;
    sqlite3_stmt* m_stmt;
    int m_bind_error = SQLITE_OK;
};

// A transaction: BEGIN IMMEDIATE (write: takes the write lock now, so it never fails
// midway with SQLITE_BUSY on upgrade) or BEGIN DEFERRED (read: one consistent WAL
// snapshot). Rolls back in the destructor unless committed.
class Transaction {
  public:
    enum class Kind { read, write };
    // Begins; fails io_error (e.g. busy past the timeout).
    static Result<Transaction> begin(Connection& connection, Kind kind);
    Transaction(Transaction&& other) noexcept
        : m_connection(other.m_connection), m_open(other.m_open) {
        other.m_open = false;
    }
    Transaction& operator=(Transaction&&) = delete;
    ~Transaction();
    // Commits; fails io_error (then the transaction is rolled back).
    Result<void> commit();

  private:
    explicit Transaction(Connection& connection) : m_connection(&connection), m_open(true) {}
    Connection* m_connection;
    bool m_open;
};

} // namespace caustics::store::sqlite
