// SPDX-License-Identifier: Apache-2.0
// The live-server CacheBackend (`caustics-cache --server HOST:PORT`): caustics.v1 calls
// through net::AdminClient (CacheClient's deadlines and retries), replies mapped into the
// CLI's rows (cache_model.h, cache_server_meshes.h) so that every command prints what it
// prints offline: tables (ListTables, GetTableInfo), meshes
// (ListMeshes), counters and store totals (GetStats), verification (VerifyTable),
// evictions with their meshes (EvictTables) and exports that count as no use of the
// table (StreamTable with inspect).
#include <algorithm>
#include <chrono>
#include <utility>

#include "client/cli/cache_backend.h"
#include "client/cli/cache_server_meshes.h"
#include "client/net/admin_client.h"

namespace caustics::cli {
namespace {

// Returns the status named at the start of a VerifyTable problem ("name: message").
VerifyRow verify_result_of(const net::RemoteVerifyResult& r) {
    VerifyRow out{r.key, VerifyStatus::ok, ""};
    if (r.ok)
        return out;
    const std::string_view problem = r.problem;
    const std::string_view name = problem.substr(0, problem.find(": "));
    out.status = VerifyStatus::undecodable;  // when the name is not one we know
    out.message = r.problem;
    for (auto s : {VerifyStatus::missing, VerifyStatus::size_mismatch,
                   VerifyStatus::checksum_mismatch, VerifyStatus::format_newer,
                   VerifyStatus::undecodable, VerifyStatus::header_mismatch}) {
        if (verify_status_name(s) == name) {
            out.status = s;
            out.message = name.size() + 2 <= problem.size()
                              ? std::string(problem.substr(name.size() + 2))
                              : std::string();
            break;
        }
    }
    return out;
}

class ServerCacheBackend final : public CacheBackend {
  public:
    ServerCacheBackend(std::string address, std::unique_ptr<net::AdminClient> admin)
        : m_address(std::move(address)), m_admin(std::move(admin)) {}

    std::string describe() const override { return "server " + m_address; }

    Result<std::vector<TableRow>> list_tables() override {
        CAUSTICS_TRY_ASSIGN(const auto remote, m_admin->list_tables(std::nullopt));
        std::vector<TableRow> rows;
        rows.reserve(remote.size());
        for (const auto& r : remote)
            if (r.state == net::RemoteTableState::complete)
                rows.push_back(table_row_of(r));
        std::sort(rows.begin(), rows.end(),
                  [](const auto& a, const auto& b) { return a.key < b.key; });
        return rows;
    }

    Result<std::vector<MeshRow>> list_meshes() override {
        CAUSTICS_TRY_ASSIGN(const auto remote, m_admin->list_meshes());
        std::vector<MeshRow> rows;
        rows.reserve(remote.size());
        for (const auto& m : remote)
            rows.push_back(mesh_row_of(m));
        return rows;  // ordered by hash, as the server sends them
    }

    Result<std::optional<TableRow>> find_table(const table::TableKey& key) override {
        CAUSTICS_TRY_ASSIGN(const auto r, m_admin->table_record(key));
        if (r.state != net::RemoteTableState::complete)
            return std::optional<TableRow>();
        return std::optional<TableRow>(table_row_of(r));
    }

    Result<CacheStats> stats() override {
        CAUSTICS_TRY_ASSIGN(const auto remote, m_admin->stats());
        CacheStats out;
        for (const auto& c : remote.counters)
            out.counters.push_back(
                CounterRow{c.name, static_cast<std::int64_t>(c.value), c.description});
        out.summary.tables = remote.totals.tables;
        out.summary.table_entries = remote.table_entries;
        out.summary.table_bytes = remote.totals.table_bytes;
        out.summary.meshes = remote.totals.meshes;
        out.summary.mesh_bytes = remote.mesh_bytes;
        out.summary.jobs_unfinished = remote.jobs_unfinished;
        out.summary.file_bytes = remote.file_bytes;
        out.summary.schema_version = static_cast<int>(remote.schema_version);
        return out;
    }

    Result<VerifyRow> verify(const table::TableKey& key) override {
        auto results = m_admin->verify(key, false);
        if (!results && results.error().code == ErrorCode::not_found)
            return VerifyRow{key, VerifyStatus::missing,
                                       "no table under this key"};
        CAUSTICS_TRY(results);
        for (const auto& r : *results)
            if (r.key == key)
                return verify_result_of(r);
        return fail(ErrorCode::io_error,
                    "server " + m_address + ": VerifyTable: no result for the key asked");
    }

    // Verified first (VerifyTable changes nothing), so that a corrupt table is reported
    // unusable, as offline, instead of being evicted by the stream's read. The stream is
    // an inspection read: the server counts nothing and leaves last_access.
    Result<std::optional<table::Table>> fetch_table(const table::TableKey& key) override {
        CAUSTICS_TRY_ASSIGN(const auto check, verify(key));
        if (check.status != VerifyStatus::ok)
            return std::optional<table::Table>();
        auto table = m_admin->inspect_fetch(key);
        if (!table && table.error().code == ErrorCode::not_found)
            return std::optional<table::Table>();
        CAUSTICS_TRY(table);
        return std::optional<table::Table>(std::move(*table));
    }

    Result<bool> evict(const table::TableKey& key, bool dry_run) override {
        const table::TableKey keys[] = {key};
        CAUSTICS_TRY_ASSIGN(const auto out, m_admin->evict_keys(keys, dry_run));
        return std::find(out.evicted.begin(), out.evicted.end(), key) != out.evicted.end();
    }

    // The rows of the evicted tables come from a listing made just before (EvictTables
    // names their keys), the meshes from the answer.
    Result<EvictReport> evict_older_than(std::int64_t age_seconds,
                                                bool dry_run) override {
        CAUSTICS_TRY_ASSIGN(const auto before, list_tables());
        CAUSTICS_TRY_ASSIGN(const auto out, m_admin->evict_older_than(age_seconds, dry_run));
        return evict_report_of(out, before);
    }

  private:
    std::string m_address;
    std::unique_ptr<net::AdminClient> m_admin;
};

}  // namespace

Result<std::unique_ptr<CacheBackend>> open_server_backend(const std::string& address) {
    return open_server_backend(address, std::string());
}

Result<std::unique_ptr<CacheBackend>> open_server_backend(const std::string& address,
                                                          const std::string& token) {
    net::ClientOptions options;
    options.token = token;
    options.connect_timeout = std::chrono::milliseconds(5'000);
    options.call_timeout = std::chrono::milliseconds(120'000);  // verify/evict of a big store
    options.stream_timeout = std::chrono::milliseconds(600'000);
    options.max_attempts = 2;
    auto admin = net::AdminClient::connect(address, options);
    CAUSTICS_TRY(admin->wait_connected());
    return std::unique_ptr<CacheBackend>(new ServerCacheBackend(address, std::move(admin)));
}

} // namespace caustics::cli
