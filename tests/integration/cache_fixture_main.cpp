// SPDX-License-Identifier: Apache-2.0
// caustics-cache-fixture: test tool that fills a store DB the way the server will: it
// computes every table of a scene in-process and stores the chain's meshes (canonical
// bytes) and the tables (with mesh hashes and the key text) in one SqliteStore.
//
// usage: caustics-cache-fixture SCENE.json DB [--age-days N] [--threads N]
//   --age-days N  store with the clock set N days back (for evict --older-than tests)
// Prints one line per table: "stored KEY CHAIN light L receiver R entries N payload B",
// then "db_bytes B" (the file size after close). Exit 1 on any error.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "common/bounds/table_compute.h"
#include "common/bounds/table_key.h"
#include "common/scene/mesh_hash.h"
#include "common/scene/scene.h"
#include "common/table/table_io.h"
#include "server/store/sqlite_store.h"

namespace {

int die(const std::string& message) {
    std::fprintf(stderr, "caustics-cache-fixture: error: %s\n", message.c_str());
    return 1;
}

}  // namespace

int main(int argc, char** argv) {
    using namespace caustics;
    if (argc < 3)
        return die("usage: caustics-cache-fixture SCENE.json DB [--age-days N] [--threads N]");
    long age_days = 0;
    int threads = 2;
    for (int k = 3; k + 1 < argc; k += 2) {
        const std::string flag = argv[k];
        if (flag == "--age-days")
            age_days = std::strtol(argv[k + 1], nullptr, 10);
        else if (flag == "--threads")
            threads = static_cast<int>(std::strtol(argv[k + 1], nullptr, 10));
        else
            return die("unknown option " + flag);
    }
    auto scene = scene::load_scene(argv[1]);
    if (!scene)
        return die(scene.error().message);
    bounds::ComputeOptions compute;
    compute.threads = threads;
    compute.progress = false;
    auto result = bounds::compute_tables(*scene, compute);
    if (!result)
        return die(result.error().message);

    store::OpenOptions options;
    const std::int64_t shift = static_cast<std::int64_t>(age_days) * 86400;
    options.clock = [shift] {
        return std::chrono::duration_cast<std::chrono::seconds>(
                   std::chrono::system_clock::now().time_since_epoch())
                   .count() -
               shift;
    };
    const std::filesystem::path db_path = argv[2];
    {
        auto db = store::SqliteStore::open(db_path, options);
        if (!db)
            return die(db.error().message);
        const bounds::BoundParams params = bounds::bound_params_of(*scene);
        for (std::size_t k = 0; k < result->tables.size(); ++k) {
            const table::Table& t = result->tables[k];
            const bounds::TableSpec& spec = result->reports[k].spec;
            std::vector<store::MeshHash> hashes;
            for (int o : bounds::specular_objects_for(*scene, spec.chain)) {
                const auto& mesh = scene->mesh_of(static_cast<std::size_t>(o));
                const auto bytes = scene::canonical_mesh_bytes(mesh);
                const auto hash = scene::hash_mesh(mesh);
                if (auto put = (*db)->put_mesh(hash, bytes); !put)
                    return die(put.error().message);
                hashes.push_back(hash);
            }
            auto record = store::make_table_record(t, hashes, "caustics-cache-fixture",
                                                   result->reports[k].seconds);
            record.params = bounds::describe_table_key(*scene, spec, params);
            const auto payload = table::serialize(t);
            if (auto put = (*db)->put_table(record, payload); !put)
                return die(put.error().message);
            if (auto stat = (*db)->add_stat(store::Statistic::table_computed, 1); !stat)
                return die(stat.error().message);
            std::printf("stored %s %s light %u receiver %u entries %llu payload %zu\n",
                        store::key_to_hex(t.header().key).c_str(),
                        std::string(scene::chain_name(t.chain())).c_str(), t.header().light,
                        t.header().receiver, static_cast<unsigned long long>(t.entry_count()),
                        payload.size());
        }
    }
    std::error_code ec;
    std::printf("db_bytes %llu\n",
                static_cast<unsigned long long>(std::filesystem::file_size(db_path, ec)));
    return 0;
}
