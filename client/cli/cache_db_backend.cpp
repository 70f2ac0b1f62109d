// SPDX-License-Identifier: Apache-2.0
// The offline CacheBackend: the cache DB file opened through the server's public offline
// API (server/api/offline_store.h; read-only unless the command evicts), its records
// converted into the CLI's rows (cache_model.h).
#include <utility>

#include "client/cli/cache_backend.h"
#include "server/api/offline_store.h"

namespace caustics::cli {
namespace {

TableRow row_of(const store::TableRecord& r) {
    return TableRow{r.key,           r.mesh_hashes, r.chain,      r.light,
                    r.receiver,      r.res,         r.params,     r.producer,
                    r.format_version, r.entries,    r.payload_bytes, r.checksum,
                    r.created_at,    r.last_access, r.compute_seconds};
}

MeshRow row_of(const store::MeshRecord& m) {
    return MeshRow{m.hash, m.triangles, m.bytes, m.created_at};
}

VerifyStatus status_of(store::VerifyStatus s) {
    switch (s) {
    case store::VerifyStatus::ok: return VerifyStatus::ok;
    case store::VerifyStatus::missing: return VerifyStatus::missing;
    case store::VerifyStatus::size_mismatch: return VerifyStatus::size_mismatch;
    case store::VerifyStatus::checksum_mismatch: return VerifyStatus::checksum_mismatch;
    case store::VerifyStatus::format_newer: return VerifyStatus::format_newer;
    case store::VerifyStatus::undecodable: return VerifyStatus::undecodable;
    case store::VerifyStatus::header_mismatch: return VerifyStatus::header_mismatch;
    }
    return VerifyStatus::undecodable;
}

class DbCacheBackend final : public CacheBackend {
  public:
    DbCacheBackend(std::filesystem::path path, std::unique_ptr<store::Store> store)
        : m_path(std::move(path)), m_store(std::move(store)) {}

    std::string describe() const override {
        return "db " + m_path.string() + (m_store->read_only() ? " (read-only)" : "");
    }
    Result<std::vector<TableRow>> list_tables() override {
        CAUSTICS_TRY_ASSIGN(const auto rows, m_store->list_tables(std::nullopt));
        std::vector<TableRow> out;
        out.reserve(rows.size());
        for (const auto& r : rows)
            out.push_back(row_of(r));
        return out;
    }
    Result<std::vector<MeshRow>> list_meshes() override {
        CAUSTICS_TRY_ASSIGN(const auto rows, m_store->list_meshes());
        std::vector<MeshRow> out;
        out.reserve(rows.size());
        for (const auto& m : rows)
            out.push_back(row_of(m));
        return out;
    }
    Result<std::optional<TableRow>> find_table(const table::TableKey& key) override {
        CAUSTICS_TRY_ASSIGN(const auto row, m_store->find_table(key));
        if (!row)
            return std::optional<TableRow>();
        return std::optional<TableRow>(row_of(*row));
    }
    Result<CacheStats> stats() override {
        CacheStats out;
        CAUSTICS_TRY_ASSIGN(const store::StatCounters counters, m_store->read_stats());
        for (const store::StatisticInfo& info : store::statistic_infos())
            if (!info.retired)
                out.counters.push_back(CounterRow{std::string(info.name), counters.get(info.id),
                                                  std::string(info.description)});
        CAUSTICS_TRY_ASSIGN(const store::StoreSummary s, m_store->summarize());
        out.summary = StoreTotals{s.tables,     s.table_entries,   s.table_bytes,
                                  s.meshes,     s.mesh_bytes,      s.jobs_unfinished,
                                  s.file_bytes, s.schema_version};
        return out;
    }
    Result<VerifyRow> verify(const table::TableKey& key) override {
        CAUSTICS_TRY_ASSIGN(const store::VerifyResult r, m_store->verify_table(key));
        return VerifyRow{r.key, status_of(r.status), r.message};
    }
    Result<std::optional<table::Table>> fetch_table(const table::TableKey& key) override {
        return m_store->get_table(key, store::ReadMode::inspect);
    }
    Result<bool> evict(const table::TableKey& key, bool dry_run) override {
        if (dry_run) {
            CAUSTICS_TRY_ASSIGN(auto row, m_store->find_table(key));
            return row.has_value();
        }
        return m_store->evict_table(key);
    }
    Result<EvictReport> evict_older_than(std::int64_t age_seconds, bool dry_run) override {
        CAUSTICS_TRY_ASSIGN(const store::EvictReport r,
                            m_store->evict_older_than(age_seconds, dry_run));
        EvictReport out;
        for (const auto& t : r.tables)
            out.tables.push_back(row_of(t));
        for (const auto& m : r.meshes)
            out.meshes.push_back(row_of(m));
        out.bytes = r.bytes;
        return out;
    }

  private:
    std::filesystem::path m_path;
    std::unique_ptr<store::Store> m_store;
};

}  // namespace

Result<std::unique_ptr<CacheBackend>> open_db_backend(const std::filesystem::path& path,
                                                      bool writable) {
    CAUSTICS_TRY_ASSIGN(auto db, server_api::open_offline_store(path, writable));
    return std::unique_ptr<CacheBackend>(new DbCacheBackend(path, std::move(db)));
}

}  // namespace caustics::cli
