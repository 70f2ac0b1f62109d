// SPDX-License-Identifier: Apache-2.0
// DbLock: which live processes use a store file, told by flock(2) on "<db>.lock" beside
// it (server/README.md "One server per DB file"). caustics-server holds it exclusively,
// so a second server (or a server while renders use the file) refuses to start; each
// embedded service (caustics-render without --server) holds it shared, so renders share
// a DB with each other but not with a server. The kernel drops a lock when its process
// dies (SIGKILL and OOM kills included), so "no live process uses the DB" is exactly
// "an exclusive lock can be taken now": only then are unfinished job rows stale.
// A separate file, not the DB: SQLite's own POSIX locks on the DB would be dropped by
// closing any other descriptor of it (POSIX lock semantics).
#pragma once

#include <filesystem>

#include "common/util/result.h"

namespace caustics::store {

enum class LockMode { shared, exclusive };

class DbLock {
  public:
    // Takes the lock on db_lock_path(db) without waiting, creating the lock file (mode
    // 0644) when missing. Fails io_error "... in use by another process ..." when a
    // conflicting lock is held, io_error when the file cannot be opened.
    static Result<DbLock> acquire(const std::filesystem::path& db, LockMode mode);
    // Returns whether a live process holds any lock on db's lock file; never creates it
    // (false when it does not exist). For read-only inspection.
    static Result<bool> in_use(const std::filesystem::path& db);

    DbLock(DbLock&& other) noexcept : m_fd(other.m_fd) { other.m_fd = -1; }
    DbLock& operator=(DbLock&& other) noexcept;
    DbLock(const DbLock&) = delete;
    DbLock& operator=(const DbLock&) = delete;
    // Releases the lock (closes the descriptor).
    ~DbLock();

  private:
    explicit DbLock(int fd) : m_fd(fd) {}
    int m_fd = -1;
};

// Returns "<db>.lock" beside the file `db` resolves to (symlinks and "." / ".." resolved,
// so every spelling of one DB path shares one lock).
std::filesystem::path db_lock_path(const std::filesystem::path& db);

}  // namespace caustics::store
