// SPDX-License-Identifier: Apache-2.0
// The offline CacheBackend: a SqliteStore opened on the DB file (read-only unless the
// command evicts).
#include <utility>

#include "client/cli/cache_backend.h"
#include "server/store/sqlite_store.h"

namespace caustics::cli {
namespace {

class DbCacheBackend final : public CacheBackend {
  public:
    explicit DbCacheBackend(std::unique_ptr<store::SqliteStore> store)
        : m_store(std::move(store)) {}

    std::string describe() const override {
        return "db " + m_store->path().string() + (m_store->read_only() ? " (read-only)" : "");
    }
    Result<std::vector<store::TableRecord>> list_tables() override {
        return m_store->list_tables(std::nullopt);
    }
    Result<std::vector<store::MeshRecord>> list_meshes() override {
        return m_store->list_meshes();
    }
    Result<std::optional<store::TableRecord>> find_table(const table::TableKey& key) override {
        return m_store->find_table(key);
    }
    Result<CacheStats> stats() override {
        CacheStats out;
        CAUSTICS_TRY_ASSIGN(out.counters, m_store->read_stats());
        CAUSTICS_TRY_ASSIGN(out.summary, m_store->summarize());
        return out;
    }
    Result<store::VerifyResult> verify(const table::TableKey& key) override {
        return m_store->verify_table(key);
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
    Result<store::EvictReport> evict_older_than(std::int64_t age_seconds,
                                                bool dry_run) override {
        return m_store->evict_older_than(age_seconds, dry_run);
    }

  private:
    std::unique_ptr<store::SqliteStore> m_store;
};

}  // namespace

Result<std::unique_ptr<CacheBackend>> open_db_backend(const std::filesystem::path& path,
                                                      bool writable) {
    store::OpenOptions options;
    options.read_only = !writable;
    options.create = false;  // inspecting never creates a DB
    CAUSTICS_TRY_ASSIGN(auto db, store::SqliteStore::open(path, options));
    return std::unique_ptr<CacheBackend>(new DbCacheBackend(std::move(db)));
}

} // namespace caustics::cli
