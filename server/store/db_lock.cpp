// SPDX-License-Identifier: Apache-2.0
#include "server/store/db_lock.h"

#include <cerrno>
#include <cstring>
#include <string>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace caustics::store {
namespace {

std::string errno_text() { return std::strerror(errno); }

}  // namespace

std::filesystem::path db_lock_path(const std::filesystem::path& db) {
    // Beside the real file: a symlink or another spelling of the path finds the same lock.
    std::error_code ec;
    std::filesystem::path real = std::filesystem::weakly_canonical(db, ec);
    if (ec || real.empty())
        real = db;
    return std::filesystem::path(real.string() + ".lock");
}

Result<DbLock> DbLock::acquire(const std::filesystem::path& db, LockMode mode) {
    const std::filesystem::path path = db_lock_path(db);
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
        return fail(ErrorCode::io_error,
                    path.string() + ": cannot open the DB lock file: " + errno_text());
    const int op = (mode == LockMode::exclusive ? LOCK_EX : LOCK_SH) | LOCK_NB;
    int rc;
    do {
        rc = ::flock(fd, op);
    } while (rc != 0 && errno == EINTR);
    if (rc != 0) {
        const int saved = errno;
        ::close(fd);
        if (saved == EWOULDBLOCK)
            return fail(ErrorCode::io_error,
                        db.string() + ": in use by another process (" +
                            (mode == LockMode::exclusive
                                 ? "a caustics-server, or a caustics-render using it as its "
                                   "embedded cache"
                                 : "a caustics-server") +
                            ", holding " + path.string() + ")");
        return fail(ErrorCode::io_error,
                    path.string() + ": cannot lock: " + std::strerror(saved));
    }
    return DbLock(fd);
}

Result<bool> DbLock::in_use(const std::filesystem::path& db) {
    const std::filesystem::path path = db_lock_path(db);
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        if (errno == ENOENT)
            return false;  // every holder creates the file first
        return fail(ErrorCode::io_error,
                    path.string() + ": cannot open the DB lock file: " + errno_text());
    }
    int rc;
    do {
        rc = ::flock(fd, LOCK_EX | LOCK_NB);  // flock needs no write access
    } while (rc != 0 && errno == EINTR);
    const int saved = errno;
    ::close(fd);  // also releases the probe's lock
    if (rc == 0)
        return false;
    if (saved == EWOULDBLOCK)
        return true;
    return fail(ErrorCode::io_error, path.string() + ": cannot probe the lock: " +
                                         std::strerror(saved));
}

DbLock& DbLock::operator=(DbLock&& other) noexcept {
    if (this != &other) {
        if (m_fd >= 0)
            ::close(m_fd);
        m_fd = other.m_fd;
        other.m_fd = -1;
    }
    return *this;
}

DbLock::~DbLock() {
    if (m_fd >= 0)
        ::close(m_fd);
}

}  // namespace caustics::store
