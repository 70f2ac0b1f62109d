// SPDX-License-Identifier: Apache-2.0
// caustics-fetch-bench: the table-fetch load test of the cache service. N concurrent
// worker clients (one TCP connection each, through client/net's CacheClient: banded
// stream, end-to-end checksum, full decode) fetch every table of a scene from one server
// on loopback. Prints per-client times, aggregate MB/s and entries/s, and the bytes per
// entry in memory, serialized (the stored blob) and on the wire. Measurements only: no
// time is asserted; it fails only when a client does not get a valid, identical table.
#include <unistd.h>

#include <algorithm>
#include <barrier>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <thread>
#include <vector>

#include "client/net/cache_client.h"
#include "client/net/embedded.h"
#include "client/net/table_fetch.h"
#include "client/net/table_spec.h"
#include "common/scene/scene.h"
#include "common/table/key_text.h"
#include "common/table/table_io.h"

namespace {

using namespace caustics;
using Clock = std::chrono::steady_clock;

constexpr const char* k_usage = R"(usage: caustics-fetch-bench SCENE.json [options]

Fetches every table of SCENE.json with N concurrent clients (one connection each) from
one cache server on loopback and prints throughput and bytes per entry.

Options:
  --clients N      concurrent clients (default 32)
  --server H:P     use a running caustics-server (default: start the service in this
                   process on 127.0.0.1:0 with a DB in a temp folder, or --db)
  --db PATH        SQLite file of the in-process server
  --threads N      bounder threads of the in-process server (default: all cores)
)";

struct Options {
    std::string scene;
    int clients = 32;
    std::optional<std::string> server;
    std::optional<std::string> db;
    int threads = 0;
};

[[noreturn]] void usage(const std::string& message) {
    std::fprintf(stderr, "caustics-fetch-bench: %s\n%s", message.c_str(), k_usage);
    std::exit(2);
}

Options parse(int argc, char** argv) {
    Options o;
    for (int k = 1; k < argc; ++k) {
        const std::string_view arg = argv[k];
        auto value = [&]() -> std::string {
            if (k + 1 >= argc)
                usage(std::string(arg) + " needs a value");
            return argv[++k];
        };
        if (arg == "--clients")
            o.clients = std::max(1, std::atoi(value().c_str()));
        else if (arg == "--server")
            o.server = value();
        else if (arg == "--db")
            o.db = value();
        else if (arg == "--threads")
            o.threads = std::atoi(value().c_str());
        else if (arg == "-h" || arg == "--help")
            usage("help");
        else if (!arg.empty() && arg[0] != '-' && o.scene.empty())
            o.scene = std::string(arg);
        else
            usage("unknown argument " + std::string(arg));
    }
    if (o.scene.empty())
        usage("no scene given");
    return o;
}

double since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

int run(const Options& options) {
    auto sc = scene::load_scene(options.scene);
    if (!sc) {
        std::fprintf(stderr, "caustics-fetch-bench: %s\n", sc.error().message.c_str());
        return 1;
    }
    const net::SceneRequests requests = net::scene_requests(*sc);
    if (requests.tables.empty()) {
        std::fprintf(stderr, "caustics-fetch-bench: the scene calls for no table\n");
        return 1;
    }
    // The server: a running one, or the service started here on a loopback port.
    std::unique_ptr<net::EmbeddedService> local;
    std::string target;
    std::string temp_dir;
    if (options.server) {
        target = *options.server;
    } else {
        net::EmbeddedOptions eo;
        if (options.db) {
            eo.db_path = *options.db;
        } else {
            std::string pattern = "/tmp/caustics-fetch-bench-XXXXXX";
            if (!::mkdtemp(pattern.data()))
                return 1;
            temp_dir = pattern;
            eo.db_path = temp_dir + "/cache.db";
        }
        eo.listen = "127.0.0.1:0";
        eo.threads = options.threads;
        auto started = net::EmbeddedService::start(eo);
        if (!started) {
            std::fprintf(stderr, "caustics-fetch-bench: %s\n", started.error().message.c_str());
            return 1;
        }
        local = std::move(*started);
        target = "127.0.0.1:" + std::to_string(local->port());
    }
    // Warm-up: one worker gets the tables (computing them if the server lacks them).
    net::FetchReport warm;
    std::vector<table::Table> reference;
    {
        auto client = net::CacheClient::connect(target);
        net::FetchOptions fo;
        fo.progress = true;
        auto got = net::fetch_scene_tables(*client, requests, fo, &warm);
        if (!got) {
            std::fprintf(stderr, "caustics-fetch-bench: %s\n", got.error().message.c_str());
            return 1;
        }
        reference = std::move(*got);
    }
    std::uint64_t entries = 0, serialized = 0, memory = 0;
    for (const table::Table& t : reference) {
        entries += t.entry_count();
        serialized += table::serialize(t).size();
        memory += t.bytes();
    }
    std::printf("server %s%s; scene %s: %zu table(s), %llu entries, %.2f MB serialized\n",
                target.c_str(), local ? " (in this process)" : "", options.scene.c_str(),
                reference.size(), static_cast<unsigned long long>(entries),
                static_cast<double>(serialized) / 1e6);
    std::printf("warm-up fetch: %zu computed, %zu cached, %.2f s (precompute wait %.2f s)\n",
                warm.computed, warm.hits, warm.seconds, warm.wait_seconds);

    // The load: every client connects first, then all start streaming together.
    const int n = options.clients;
    std::vector<double> seconds(static_cast<std::size_t>(n), 0.0);
    std::vector<net::ClientStats> stats(static_cast<std::size_t>(n));
    std::vector<std::string> errors(static_cast<std::size_t>(n));
    std::barrier start_line(n + 1);
    std::vector<std::thread> threads;
    for (int c = 0; c < n; ++c)
        threads.emplace_back([&, c] {
            const auto k = static_cast<std::size_t>(c);
            auto client = net::CacheClient::connect(target);
            auto connected = client->wait_connected();
            start_line.arrive_and_wait();
            if (!connected) {
                errors[k] = connected.error().message;
                return;
            }
            const auto t0 = Clock::now();
            for (std::size_t t = 0; t < requests.tables.size(); ++t) {
                auto got = client->fetch_table(requests.tables[t].key);
                if (!got) {
                    errors[k] = got.error().message;
                    return;
                }
                if (got->entry_count() != reference[t].entry_count() ||
                    got->header().key != reference[t].header().key) {
                    errors[k] = "table " + table::short_key(requests.tables[t].key) + " differs";
                    return;
                }
            }
            seconds[k] = since(t0);
            stats[k] = client->stats();
        });
    start_line.arrive_and_wait();
    const auto t0 = Clock::now();
    for (std::thread& t : threads)
        t.join();
    const double wall = since(t0);

    int failed = 0;
    std::uint64_t wire = 0, payload = 0, resumes = 0;
    for (int c = 0; c < n; ++c) {
        const auto k = static_cast<std::size_t>(c);
        if (!errors[k].empty()) {
            ++failed;
            std::fprintf(stderr, "client %d: %s\n", c, errors[k].c_str());
        }
        wire += stats[k].wire_bytes;
        payload += stats[k].table_bytes;
        resumes += stats[k].stream_resumes;
    }
    std::vector<double> sorted = seconds;
    std::sort(sorted.begin(), sorted.end());
    const double total_entries = static_cast<double>(entries) * (n - failed);
    std::printf("%d clients: %d complete, %d failed; wall %.2f s; per client min %.2f / "
                "median %.2f / max %.2f s; stream resumes %llu\n",
                n, n - failed, failed, wall, sorted.front(), sorted[sorted.size() / 2],
                sorted.back(), static_cast<unsigned long long>(resumes));
    std::printf("throughput: %.1f MB/s of table bytes, %.3g entries/s (aggregate over "
                "clients)\n",
                static_cast<double>(payload) / 1e6 / wall, total_entries / wall);
    const double e = static_cast<double>(entries);
    std::printf("bytes per entry: %.3f in memory (Table::bytes), %.3f serialized (stored "
                "blob), %.3f on the wire (TableBand messages incl. gRPC prefix; HTTP/2 "
                "frame headers not counted)\n",
                static_cast<double>(memory) / e, static_cast<double>(serialized) / e,
                static_cast<double>(wire) / (n - failed > 0 ? n - failed : 1) / e);
    local.reset();
    if (!temp_dir.empty()) {
        std::error_code ec;
        std::filesystem::remove_all(temp_dir, ec);
    }
    return failed == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) { return run(parse(argc, argv)); }
