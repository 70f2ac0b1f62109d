// SPDX-License-Identifier: Apache-2.0
// caustics-server: the long-running precompute cache service (DESIGN.md §2).
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <string_view>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <pthread.h>

#include "common/util/log.h"
#include "common/util/parallel.h"
#include "server/config/server_config.h"
#include "server/service/cache_core.h"
#include "server/service/service_host.h"
#include "server/store/db_lock.h"
#include "server/store/sqlite_store.h"

namespace {

using namespace caustics;

int fatal(const std::string& message) {
    std::fprintf(stderr, "caustics-server: error: %s\n", message.c_str());
    return 1;
}

int run(const config::ServerConfig& cfg, std::string token) {
    // Signals are handled by sigwait in this thread: block them before any thread starts
    // so every thread inherits the mask.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGTERM);
    sigaddset(&signals, SIGINT);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);

    std::error_code ec;
    if (cfg.db.has_parent_path())
        std::filesystem::create_directories(cfg.db.parent_path(), ec);
    // One server per DB file, and none while renders use it as their embedded cache:
    // held until the process ends (server/README.md "One server per DB file").
    auto db_lock = store::DbLock::acquire(cfg.db, store::LockMode::exclusive);
    if (!db_lock)
        return fatal(db_lock.error().message + "; one caustics-server per DB file");
    store::OpenOptions open_options;
    auto store = store::SqliteStore::open(cfg.db, open_options);
    if (!store)
        return fatal(store.error().message);

    service::CoreOptions core_options;
    core_options.scheduler.threads = cfg.threads;
    core_options.scheduler.max_jobs = cfg.max_jobs;
    core_options.scheduler.max_queued = cfg.max_queued;
    core_options.scheduler.producer = std::string("caustics-server ") + CAUSTICS_VERSION;
    // One line a minute per running job at every verbosity, -q included (--help).
    core_options.scheduler.heartbeat = [](const std::string& line) {
        std::fprintf(stderr, "caustics: progress: %s\n", line.c_str());
    };
    service::CacheCore core(**store, core_options);
    const auto recovered = core.recover();
    if (!recovered)
        return fatal(recovered.error().message);

    // A --port-file that cannot be written fails before serving: scripts wait for it.
    const std::string port_tmp = cfg.port_file.string() + ".tmp";
    std::ofstream port_out;
    if (!cfg.port_file.empty()) {
        port_out.open(port_tmp, std::ios::trunc);
        if (!port_out)
            return fatal("--port-file " + cfg.port_file.string() + ": cannot write " +
                         port_tmp + ": " + std::strerror(errno));
    }
    service::HostOptions host_options;
    host_options.listen = cfg.listen;
    host_options.max_message_bytes = cfg.max_message_bytes;
    host_options.max_mesh_bytes = cfg.max_mesh_bytes;
    host_options.token = std::move(token);
    host_options.max_idle_ms = cfg.idle_timeout_seconds * 1000;
    auto host = service::ServiceHost::start(core, host_options);
    if (!host) {
        if (port_out.is_open()) {
            port_out.close();
            std::filesystem::remove(port_tmp, ec);
        }
        return fatal(host.error().message);
    }
    if (!cfg.port_file.empty()) {
        port_out << (*host)->port() << "\n";
        port_out.close();
        if (!port_out) {
            std::filesystem::remove(port_tmp, ec);
            return fatal("--port-file " + port_tmp + ": write failed");
        }
        std::filesystem::rename(port_tmp, cfg.port_file, ec);  // never seen half-written
        if (ec) {
            std::filesystem::remove(port_tmp, ec);
            return fatal("--port-file " + cfg.port_file.string() + ": cannot rename " +
                         port_tmp + " onto it: " + ec.message());
        }
    }
    const int threads = cfg.threads > 0 ? cfg.threads : default_thread_count();
    log::info(fmt::format("listening on {} (port {}), db {}, {} bounder threads, max-jobs {}, "
                          "{} jobs restarted{}",
                          cfg.listen, (*host)->port(), cfg.db.string(), threads, cfg.max_jobs,
                          *recovered, cfg.token_file.empty() ? "" : ", token required"));

    int sig = 0;
    sigwait(&signals, &sig);
    log::info(fmt::format("signal {}: shutting down (grace {:.0f} s)", sig, cfg.grace_seconds));
    // A second signal ends the process at once; interrupted jobs restart on the next start.
    std::thread([&core, signals] {
        int again = 0;
        sigwait(&signals, &again);
        core.scheduler().abandon();
        log::warn("second signal: exiting now; running jobs restart on the next start");
        std::_Exit(1);
    }).detach();

    const auto grace = std::chrono::milliseconds(static_cast<long>(cfg.grace_seconds * 1000));
    core.scheduler().stop_dispatch();
    (*host)->shutdown(std::chrono::system_clock::now() + grace);
    if (!core.scheduler().wait_idle(std::chrono::steady_clock::now() + grace)) {
        core.scheduler().abandon();
        log::warn(fmt::format("{} running jobs did not finish within the grace period; they "
                              "restart on the next start",
                              core.scheduler().running()));
        std::fflush(stderr);
        std::_Exit(0);  // no destructors: job threads may still be running
    }
    host->reset();
    log::info("shutdown clean");
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        std::vector<std::string_view> args(argv + 1, argv + argc);
        config::ServerConfig cfg;
        const auto action = config::parse_server_args(args, cfg);
        if (!action) {
            std::fprintf(stderr, "caustics-server: %s\n", action.error().message.c_str());
            return 1;
        }
        if (*action == config::Action::help) {
            std::fputs(config::server_usage().c_str(), stdout);
            return 0;
        }
        if (*action == config::Action::version) {
            std::printf("caustics-server %s\n", CAUSTICS_VERSION);
            return 0;
        }
        if (cfg.verbosity > 0)
            log::set_threshold(log::Level::debug);
        else if (cfg.verbosity < 0)
            log::set_threshold(log::Level::warn);
        if (auto policy = config::check_listen_policy(cfg); !policy)
            return fatal(policy.error().message);
        std::string token;
        if (!cfg.token_file.empty()) {
            auto t = config::load_token(cfg.token_file);
            if (!t)
                return fatal(t.error().message);
            token = std::move(*t);
            if (auto warning = config::token_file_warning(cfg.token_file))
                log::warn(*warning);
        }
        return run(cfg, std::move(token));
    } catch (const std::exception& e) {
        return fatal(e.what());
    }
}
