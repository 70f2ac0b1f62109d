// SPDX-License-Identifier: Apache-2.0
// The live-server CacheBackend (`caustics-cache --server HOST:PORT`): caustics.v1 calls
// through net::AdminClient and net::CacheClient (one channel, their deadlines and
// retries), replies mapped into the store's record types so that every command prints
// what it prints offline. Where caustics.v1 has no call or field, the method says what
// stands in: meshes are seen through their tables (list_meshes), the producer is
// k_unknown_producer, the DB file size and schema version are 0 (stats), export counts
// as a served fetch (fetch_table), evicted meshes are inferred (evict_older_than).
#include <algorithm>
#include <chrono>
#include <map>
#include <set>
#include <span>
#include <utility>

#include "client/cli/cache_backend.h"
#include "client/cli/cache_format.h"
#include "client/cli/cache_server_meshes.h"
#include "client/net/admin_client.h"
#include "client/net/cache_client.h"

namespace caustics::cli {
namespace {

// What `show` prints as the producer: TableInfo does not carry the row's producer.
constexpr const char* k_unknown_producer = "unknown (not sent by the server)";

store::TableRecord to_record(const net::RemoteTableRecord& r) {
    store::TableRecord t;
    t.key = r.key;
    t.mesh_hashes = r.mesh_hashes;
    t.chain = r.chain;
    t.light = r.light;
    t.receiver = r.receiver;
    t.res = r.res;
    t.params = r.parameters;
    t.producer = k_unknown_producer;
    t.format_version = r.format_version;
    t.entries = r.entries;
    t.payload_bytes = r.serialized_bytes;
    t.checksum = r.checksum;
    t.created_at = r.created_unix_ms / 1000;  // the server sends unix seconds * 1000
    t.last_access = r.last_access_unix_ms / 1000;
    t.compute_seconds = r.compute_ms / 1000.0;
    return t;
}

// Returns the status named at the start of a VerifyTable problem ("name: message").
store::VerifyResult verify_result_of(const net::RemoteVerifyResult& r) {
    store::VerifyResult out{r.key, store::VerifyStatus::ok, ""};
    if (r.ok)
        return out;
    const std::string_view problem = r.problem;
    const std::string_view name = problem.substr(0, problem.find(": "));
    out.status = store::VerifyStatus::undecodable;  // when the name is not one we know
    out.message = r.problem;
    for (auto s : {store::VerifyStatus::missing, store::VerifyStatus::size_mismatch,
                   store::VerifyStatus::checksum_mismatch, store::VerifyStatus::format_newer,
                   store::VerifyStatus::undecodable, store::VerifyStatus::header_mismatch}) {
        if (store::verify_status_name(s) == name) {
            out.status = s;
            out.message = name.size() + 2 <= problem.size()
                              ? std::string(problem.substr(name.size() + 2))
                              : std::string();
            break;
        }
    }
    return out;
}

class ServerCacheBackend final : public CacheBackend, private MeshSource {
  public:
    ServerCacheBackend(std::string address, std::unique_ptr<net::AdminClient> admin,
                       std::unique_ptr<net::CacheClient> cache)
        : m_address(std::move(address)), m_admin(std::move(admin)),
          m_cache(std::move(cache)) {}

    std::string describe() const override { return "server " + m_address; }

    Result<std::vector<store::TableRecord>> list_tables() override {
        CAUSTICS_TRY_ASSIGN(const auto remote, m_admin->list_tables(std::nullopt));
        std::vector<store::TableRecord> rows;
        rows.reserve(remote.size());
        for (const auto& r : remote)
            if (r.state == net::RemoteTableState::complete)
                rows.push_back(to_record(r));
        std::sort(rows.begin(), rows.end(),
                  [](const auto& a, const auto& b) { return a.key < b.key; });
        return rows;
    }

    // caustics.v1 has no ListMeshes: the meshes are those the tables name that the
    // server has (HasMeshes), with sizes from a table's tuple space (cache_server_meshes.h).
    // Meshes no table uses are not seen; created_at is 0 (not sent).
    Result<std::vector<store::MeshRecord>> list_meshes() override {
        CAUSTICS_TRY_ASSIGN(const auto tables, list_tables());
        std::set<scene::MeshHash> hashes;
        for (const auto& t : tables)
            hashes.insert(t.mesh_hashes.begin(), t.mesh_hashes.end());
        CAUSTICS_TRY_ASSIGN(const auto present,
                            present_meshes(std::vector(hashes.begin(), hashes.end())));
        return describe_meshes(*this, present, tables);
    }

    Result<std::optional<store::TableRecord>> find_table(const table::TableKey& key) override {
        CAUSTICS_TRY_ASSIGN(const auto r, m_admin->table_record(key));
        if (r.state != net::RemoteTableState::complete)
            return std::optional<store::TableRecord>();
        return std::optional<store::TableRecord>(to_record(r));
    }

    // The DB file size and schema version are not in GetStatsResponse: both stay 0.
    Result<CacheStats> stats() override {
        CAUSTICS_TRY_ASSIGN(const auto remote, m_admin->stats());
        CacheStats out;
        for (const auto& c : remote.counters)
            if (const auto id = store::statistic_from_name(c.name))
                out.counters.set(*id, static_cast<std::int64_t>(c.value));
        CAUSTICS_TRY_ASSIGN(const auto tables, list_tables());
        out.summary.tables = remote.totals.tables;
        for (const auto& t : tables)
            out.summary.table_entries += t.entries;
        out.summary.table_bytes = remote.totals.table_bytes;
        out.summary.meshes = remote.totals.meshes;
        out.summary.mesh_bytes = remote.mesh_bytes;
        out.summary.jobs_unfinished = std::uint64_t{remote.jobs_running} + remote.jobs_queued;
        return out;
    }

    Result<store::VerifyResult> verify(const table::TableKey& key) override {
        auto results = m_admin->verify(key, false);
        if (!results && results.error().code == ErrorCode::not_found)
            return store::VerifyResult{key, store::VerifyStatus::missing,
                                       "no table under this key"};
        CAUSTICS_TRY(results);
        for (const auto& r : *results)
            if (r.key == key)
                return verify_result_of(r);
        return fail(ErrorCode::io_error,
                    "server " + m_address + ": VerifyTable: no result for the key asked");
    }

    // Verified first (VerifyTable changes nothing), so that a corrupt table is reported
    // unusable, as offline, instead of being evicted by the stream's read. The stream
    // itself counts as a client fetch on the server (bytes_served, tables_served,
    // last_access): caustics.v1 has no inspect-only read.
    Result<std::optional<table::Table>> fetch_table(const table::TableKey& key) override {
        CAUSTICS_TRY_ASSIGN(const auto check, verify(key));
        if (check.status != store::VerifyStatus::ok)
            return std::optional<table::Table>();
        auto table = m_cache->fetch_table(key);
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

    // EvictTables answers with keys and bytes only: the rows come from a listing made
    // just before, the meshes from cache_server_meshes.h (evicted_meshes).
    Result<store::EvictReport> evict_older_than(std::int64_t age_seconds,
                                                bool dry_run) override {
        CAUSTICS_TRY_ASSIGN(const auto before, list_tables());
        // Only a mesh all of whose tables are old enough can go with them (the server's
        // clock decides; a day of slack covers a client clock that is off).
        const std::int64_t cutoff = unix_now() - age_seconds + 86400;
        std::map<scene::MeshHash, bool> candidate;
        for (const auto& t : before)
            for (const auto& h : t.mesh_hashes)
                candidate.emplace(h, true).first->second &= t.last_access < cutoff;
        std::vector<scene::MeshHash> hashes;
        for (const auto& [h, old] : candidate)
            if (old)
                hashes.push_back(h);
        CAUSTICS_TRY_ASSIGN(const auto present_before, present_meshes(hashes));
        CAUSTICS_TRY_ASSIGN(const auto sizes, describe_meshes(*this, present_before, before));
        CAUSTICS_TRY_ASSIGN(const auto out, m_admin->evict_older_than(age_seconds, dry_run));
        std::map<table::TableKey, const store::TableRecord*> by_key;
        for (const auto& t : before)
            by_key[t.key] = &t;
        store::EvictReport report;
        report.bytes = out.bytes_freed;
        for (const auto& key : out.evicted) {
            const auto it = by_key.find(key);
            if (it != by_key.end()) {
                report.tables.push_back(*it->second);
            } else {  // stored after the listing: only its key is known
                store::TableRecord row;
                row.key = key;
                report.tables.push_back(std::move(row));
            }
        }
        std::optional<std::vector<scene::MeshHash>> present_after;
        if (!dry_run) {
            CAUSTICS_TRY_ASSIGN(present_after, present_meshes(present_before));
        }
        report.meshes = evicted_meshes(sizes, before, report.tables, present_after,
                                       out.bytes_freed);
        return report;
    }

  private:
    // MeshSource: which of `hashes` the server has (HasMeshes, in batches).
    Result<std::vector<scene::MeshHash>> present_meshes(
        const std::vector<scene::MeshHash>& hashes) override {
        constexpr std::size_t k_batch = 65536;  // HasMeshesRequest's limit
        std::vector<scene::MeshHash> present;
        for (std::size_t start = 0; start < hashes.size(); start += k_batch) {
            const std::span<const scene::MeshHash> batch(
                hashes.data() + start, std::min(k_batch, hashes.size() - start));
            CAUSTICS_TRY_ASSIGN(const auto missing, m_cache->missing_meshes(batch));
            const std::set<scene::MeshHash> lacking(missing.begin(), missing.end());
            for (const auto& h : batch)
                if (!lacking.contains(h))
                    present.push_back(h);
        }
        return present;
    }

    // MeshSource: the triangle count of each object of table `key`'s tuple space, in
    // object order, or nullopt when the table does not verify or is gone. Verified first:
    // InspectTable evicts a corrupt table, and listing must change nothing.
    Result<std::optional<std::vector<std::uint32_t>>> object_triangles(
        const table::TableKey& key) override {
        using Counts = std::optional<std::vector<std::uint32_t>>;
        CAUSTICS_TRY_ASSIGN(const auto check, verify(key));
        if (check.status != store::VerifyStatus::ok)
            return Counts();
        CAUSTICS_TRY_ASSIGN(const auto inspection, m_admin->inspect_table(key));
        if (!inspection)
            return Counts();
        return Counts(inspection->triangle_counts);
    }

    std::string m_address;
    std::unique_ptr<net::AdminClient> m_admin;
    std::unique_ptr<net::CacheClient> m_cache;  // on m_admin's channel
};

}  // namespace

Result<std::unique_ptr<CacheBackend>> open_server_backend(const std::string& address) {
    net::ClientOptions options;
    options.connect_timeout = std::chrono::milliseconds(5'000);
    options.call_timeout = std::chrono::milliseconds(120'000);  // verify/evict of a big store
    options.stream_timeout = std::chrono::milliseconds(600'000);
    options.max_attempts = 2;
    auto admin = net::AdminClient::connect(address, options);
    CAUSTICS_TRY(admin->wait_connected());
    auto cache = std::make_unique<net::CacheClient>(admin->channel(), address, options);
    return std::unique_ptr<CacheBackend>(
        new ServerCacheBackend(address, std::move(admin), std::move(cache)));
}

} // namespace caustics::cli
