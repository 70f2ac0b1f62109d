// SPDX-License-Identifier: Apache-2.0
#include "server/store/sqlite_db.h"

#include <algorithm>
#include <system_error>

namespace caustics::store::sqlite {
namespace {

// Returns "file:" + `path` percent-encoded (RFC 3986 unreserved characters and '/' kept),
// for sqlite3_open_v2 with SQLITE_OPEN_URI.
std::string file_uri(const std::filesystem::path& path) {
    static constexpr char k_hex[] = "0123456789ABCDEF";
    const std::string abs = std::filesystem::absolute(path).string();
    std::string out = "file:";
    for (unsigned char c : abs) {
        const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                          (c >= '0' && c <= '9') || c == '-' || c == '.' || c == '_' ||
                          c == '~' || c == '/';
        if (keep) {
            out.push_back(static_cast<char>(c));
        } else {
            out.push_back('%');
            out.push_back(k_hex[c >> 4]);
            out.push_back(k_hex[c & 15]);
        }
    }
    return out;
}

}  // namespace

Result<std::unique_ptr<Connection>> Connection::open(const std::filesystem::path& path,
                                                     bool read_only, bool create,
                                                     int busy_timeout_ms, bool immutable) {
    std::error_code ec;
    // A folder or a device is named as such (SQLite would say "disk I/O error").
    const auto status = std::filesystem::status(path, ec);
    if (ec && ec != std::errc::no_such_file_or_directory)
        return fail(ErrorCode::io_error, path.string() + ": cannot open: " + ec.message());
    if (std::filesystem::is_directory(status))
        return fail(ErrorCode::io_error,
                    path.string() + ": cannot open: it is a folder, not a store file");
    if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
        return fail(ErrorCode::io_error,
                    path.string() + ": cannot open: not a regular file");
    if ((read_only || !create) && !std::filesystem::exists(status))
        return fail(ErrorCode::not_found, path.string() + ": no such store file");
    int flags = SQLITE_OPEN_NOMUTEX;  // each connection is used by one thread at a time
    flags |= read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE;
    if (!read_only && create)
        flags |= SQLITE_OPEN_CREATE;
    std::string name = path.string();
    if (read_only && immutable) {
        flags |= SQLITE_OPEN_URI;
        name = file_uri(path) + "?immutable=1";
    }
    sqlite3* db = nullptr;
    const int rc = sqlite3_open_v2(name.c_str(), &db, flags, nullptr);
    if (rc != SQLITE_OK) {
        std::string message = path.string() + ": cannot open: " +
                              (db ? sqlite3_errmsg(db) : sqlite3_errstr(rc));
        sqlite3_close_v2(db);
        return fail(ErrorCode::io_error, std::move(message));
    }
    std::unique_ptr<Connection> connection(new Connection(db, path));
    sqlite3_extended_result_codes(db, 1);
    sqlite3_busy_timeout(db, busy_timeout_ms);
    CAUSTICS_TRY(connection->exec("PRAGMA foreign_keys = ON"));
    return connection;
}

Connection::~Connection() {
    for (auto& [sql, stmt] : m_cache)
        sqlite3_finalize(stmt);
    sqlite3_close_v2(m_db);
}

Result<void> Connection::exec(const char* sql) {
    char* message = nullptr;
    const int rc = sqlite3_exec(m_db, sql, nullptr, nullptr, &message);
    if (rc != SQLITE_OK) {
        std::string text = m_path.string() + ": " + (message ? message : sqlite3_errstr(rc)) +
                           " (" + sqlite3_errstr(rc) + ")";
        sqlite3_free(message);
        return fail(ErrorCode::io_error, std::move(text));
    }
    return {};
}

Result<Statement> Connection::prepare(const char* sql) {
    auto it = m_cache.find(sql);
    if (it == m_cache.end()) {
        sqlite3_stmt* stmt = nullptr;
        const int rc = sqlite3_prepare_v3(m_db, sql, -1, SQLITE_PREPARE_PERSISTENT, &stmt,
                                          nullptr);
        if (rc != SQLITE_OK)
            return tl::unexpected(error(std::string("prepare '") + sql + "'", rc));
        it = m_cache.emplace(sql, stmt).first;
    }
    return Statement(this, it->second);
}

Error Connection::error(std::string_view what, int rc) const {
    std::string message = m_path.string() + ": " + std::string(what) + ": " +
                          sqlite3_errmsg(m_db) + " (" + sqlite3_errstr(rc) + ")";
    return Error{ErrorCode::io_error, std::move(message)};
}

std::int64_t Connection::changes() const { return sqlite3_changes64(m_db); }

Statement::Statement(Statement&& other) noexcept
    : m_connection(other.m_connection), m_stmt(other.m_stmt),
      m_bind_error(other.m_bind_error) {
    other.m_stmt = nullptr;
}

Statement::~Statement() {
    if (m_stmt) {
        sqlite3_reset(m_stmt);
        sqlite3_clear_bindings(m_stmt);
    }
}

Statement& Statement::bind(int index, std::int64_t value) {
    const int rc = sqlite3_bind_int64(m_stmt, index, value);
    if (rc != SQLITE_OK && m_bind_error == SQLITE_OK)
        m_bind_error = rc;
    return *this;
}

Statement& Statement::bind(int index, double value) {
    const int rc = sqlite3_bind_double(m_stmt, index, value);
    if (rc != SQLITE_OK && m_bind_error == SQLITE_OK)
        m_bind_error = rc;
    return *this;
}

Statement& Statement::bind_text(int index, std::string_view text) {
    const int rc = sqlite3_bind_text64(m_stmt, index, text.data(), text.size(),
                                       SQLITE_TRANSIENT, SQLITE_UTF8);
    if (rc != SQLITE_OK && m_bind_error == SQLITE_OK)
        m_bind_error = rc;
    return *this;
}

Statement& Statement::bind_blob(int index, std::span<const std::uint8_t> bytes) {
    // SQLITE_STATIC: the caller's bytes outlive the step (bound for one statement run).
    static const std::uint8_t k_empty = 0;
    const void* data = bytes.empty() ? &k_empty : bytes.data();
    const int rc = sqlite3_bind_blob64(m_stmt, index, data, bytes.size(), SQLITE_STATIC);
    if (rc != SQLITE_OK && m_bind_error == SQLITE_OK)
        m_bind_error = rc;
    return *this;
}

Result<bool> Statement::step() {
    if (m_bind_error != SQLITE_OK)
        return tl::unexpected(m_connection->error("bind", m_bind_error));
    const int rc = sqlite3_step(m_stmt);
    if (rc == SQLITE_ROW)
        return true;
    if (rc == SQLITE_DONE)
        return false;
    return tl::unexpected(m_connection->error(sqlite3_sql(m_stmt), rc));
}

Result<void> Statement::run() {
    for (;;) {
        CAUSTICS_TRY_ASSIGN(const bool row, step());
        if (!row)
            return {};
    }
}

std::int64_t Statement::column_int(int column) const {
    return sqlite3_column_int64(m_stmt, column);
}

double Statement::column_double(int column) const {
    return sqlite3_column_double(m_stmt, column);
}

std::string Statement::column_text(int column) const {
    const auto* text = sqlite3_column_text(m_stmt, column);
    const int size = sqlite3_column_bytes(m_stmt, column);
    return text ? std::string(reinterpret_cast<const char*>(text),
                              static_cast<std::size_t>(size))
                : std::string();
}

std::span<const std::uint8_t> Statement::column_blob(int column) const {
    const auto* data = static_cast<const std::uint8_t*>(sqlite3_column_blob(m_stmt, column));
    const int size = sqlite3_column_bytes(m_stmt, column);
    return data ? std::span<const std::uint8_t>(data, static_cast<std::size_t>(size))
                : std::span<const std::uint8_t>();
}

std::array<std::uint8_t, 16> Statement::column_hash(int column) const {
    std::array<std::uint8_t, 16> out{};
    const auto blob = column_blob(column);
    if (blob.size() == out.size())
        std::copy(blob.begin(), blob.end(), out.begin());
    return out;
}

Result<Transaction> Transaction::begin(Connection& connection, Kind kind) {
    CAUSTICS_TRY(connection.exec(kind == Kind::write ? "BEGIN IMMEDIATE" : "BEGIN"));
    return Transaction(connection);
}

Transaction::~Transaction() {
    if (m_open)
        (void)m_connection->exec("ROLLBACK");
}

Result<void> Transaction::commit() {
    m_open = false;
    auto committed = m_connection->exec("COMMIT");
    if (!committed) {
        // A failed COMMIT may leave the transaction open (e.g. SQLITE_BUSY): end it.
        if (!sqlite3_get_autocommit(m_connection->handle()))
            (void)m_connection->exec("ROLLBACK");
        return committed;
    }
    return {};
}

} // namespace caustics::store::sqlite
