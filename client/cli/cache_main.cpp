// SPDX-License-Identifier: Apache-2.0
// caustics-cache: inspects and maintains the precompute cache, offline on its DB file or
// against a live server (CONTRACT.md).
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "client/cli/cache_backend.h"
#include "client/cli/cache_commands.h"
#include "client/cli/cache_format.h"
#include "client/cli/cache_jobs.h"
#include "client/cli/cache_server_meshes.h"
#include "client/cli/cli_args.h"
#include "client/cli/cli_outputs.h"
#include "server/config/token_file.h"

namespace {

constexpr const char* k_usage =
    R"(usage: caustics-cache (--server HOST:PORT | --db PATH) COMMAND [options]

Inspects and maintains the caustics precompute cache: tables keyed by mesh hash.

Commands:
  ls                           tables by mesh hash: chain, light, receiver, res, entries,
                               size, age (since last access)
  show KEY                     every stored field of one table and its parameters
  stats                        hits, misses, computed, bytes served, corrupt entries, ...
                               and the store's totals
  verify [KEY]                 re-check sizes, checksums and decoding of one or all tables
                               (exit 1 if any fails)
  evict KEY                    remove one table
  evict --older-than DURATION  remove tables not accessed for DURATION (30d, 12h, 90m,
                               45s, 2w, or sums like 1d12h) and meshes nothing uses
  export KEY --csv OUT.csv     write the table's entries as caustics-bounds CSV (OUT.csv
                               must not be the --db file or the token file: exit 2)
  jobs                         (--db only) precompute job rows: state, attempts, progress;
                               unfinished ones are stale when no live process holds the DB
  jobs --drop KEY              (--db only) remove one job row
  jobs --drop --stale          (--db only) remove every unfinished job row; refused
                               (exit 1) while a server or render holds the DB (DB.lock)
KEY is 32 hex digits or a unique prefix of at least 4.

Common options:
  --db PATH        work offline on the server's SQLite file (read-only, except evict
                   and jobs --drop; a file you may only read works too)
  --server H:P     talk to a live caustics-server (HOST:PORT, port 1..65535, IPv6 in
                   brackets: [::1]:50051)
  --token-file F   with --server: send the shared secret in file F (as the server's
                   --token-file: its first line, at least 16 characters)
  --json           machine-readable output (ls, show, stats, verify, jobs,
                   evict --older-than)
  --dry-run        evict: only print what would be removed

Options for scripting or debugging:
  -h, --help       show this help
  --version        print the version

Exit status: 0 on success; 1 on an error (unreadable store, unknown key, a table that
fails verify); 2 on a usage error.
)";

struct Options {
    std::optional<std::string> server;
    std::optional<std::string> db;
    std::optional<std::string> token_file;
    std::optional<std::string> older_than_text;
    caustics::cli::CacheCommand command;
    caustics::cli::JobsCommand jobs;
};

Options parse_options(int argc, char** argv) {
    Options o;
    caustics::cli::ArgReader args("caustics-cache", k_usage, CAUSTICS_VERSION, argc, argv);
    while (args.next()) {
        args.answer_help_or_version();
        const std::string_view arg = args.arg();
        if (arg == "--server") {
            o.server = args.host_port();
        } else if (arg == "--db") {
            o.db = args.value();
        } else if (arg == "--token-file") {
            o.token_file = args.value();
        } else if (arg == "--json") {
            o.command.json = true;
        } else if (arg == "--dry-run") {
            o.command.dry_run = true;
        } else if (arg == "--older-than") {
            o.older_than_text = args.value();
        } else if (arg == "--csv") {
            o.command.csv = args.value();
        } else if (arg == "--drop") {
            const std::string_view v = args.value();
            if (v == "--stale")
                o.jobs.drop_stale = true;
            else
                o.jobs.drop = std::string(v);
        } else {
            args.reject_unknown_option();
            if (o.command.name.empty())
                o.command.name = arg;
            else
                o.command.args.emplace_back(arg);
        }
    }
    if (o.server.has_value() == o.db.has_value())
        args.usage_error("give exactly one of --server HOST:PORT and --db PATH");
    if (o.token_file && !o.server)
        args.usage_error("--token-file only applies to --server");
    auto& c = o.command;
    if (c.name.empty())
        args.usage_error("no command given (ls, show, stats, verify, evict, export, jobs)");
    auto max_args = [&](std::size_t n) {
        if (c.args.size() > n)
            args.usage_error(c.name + ": unexpected argument '" + c.args[n] + "'");
    };
    auto need_key = [&] {
        if (c.args.empty())
            args.usage_error(c.name + " needs a KEY");
        max_args(1);
    };
    if (c.name == "ls" || c.name == "stats") {
        max_args(0);
    } else if (c.name == "show") {
        need_key();
    } else if (c.name == "verify") {
        max_args(1);
    } else if (c.name == "evict") {
        if (o.older_than_text) {
            max_args(0);
            c.older_than = caustics::cli::parse_duration(*o.older_than_text);
            if (!c.older_than)
                args.usage_error("--older-than expects a duration like 30d, 12h, 90m, 45s, "
                                 "2w or 1d12h, got '" + *o.older_than_text + "'");
        } else {
            if (c.args.empty())
                args.usage_error("evict needs a KEY or --older-than DURATION");
            need_key();
            if (c.json)
                args.usage_error("--json applies to evict --older-than, not to evict KEY");
        }
    } else if (c.name == "export") {
        need_key();
        if (!c.csv)
            args.usage_error("export needs --csv OUT.csv");
        if (c.json)
            args.usage_error("--json does not apply to export");
    } else if (c.name == "jobs") {
        max_args(0);
        if (o.server)
            args.usage_error("jobs works offline only (--db PATH)");
        if ((o.jobs.drop || o.jobs.drop_stale) && c.json)
            args.usage_error("--json applies to the jobs listing, not to --drop");
        o.jobs.json = c.json;
    } else {
        args.usage_error("unknown command '" + c.name +
                         "' (ls, show, stats, verify, evict, export, jobs)");
    }
    if ((o.jobs.drop || o.jobs.drop_stale) && c.name != "jobs")
        args.usage_error("--drop only applies to jobs");
    if (c.dry_run && c.name != "evict")
        args.usage_error("--dry-run only applies to evict");
    if (o.older_than_text && c.name != "evict")
        args.usage_error("--older-than only applies to evict");
    if (c.csv && c.name != "export")
        args.usage_error("--csv only applies to export");
    return o;
}

}  // namespace

int main(int argc, char** argv) {
    const Options options = parse_options(argc, argv);
    const auto& command = options.command;
    if (command.name == "jobs")
        return caustics::cli::run_jobs(*options.db, options.jobs, std::cout, std::cerr);
    // Offline, only a real eviction opens the file writable.
    const bool writable = command.name == "evict" && !command.dry_run;
    if (command.csv) {  // export: the CSV must not replace the DB or the token file
        std::vector<caustics::NamedPath> inputs;
        if (options.db)
            inputs.push_back({"--db", *options.db});
        if (options.token_file)
            inputs.push_back({"--token-file", *options.token_file});
        if (auto ok = caustics::cli::check_outputs("caustics-cache", inputs,
                                                   {{"--csv", *command.csv}});
            !ok) {
            std::fprintf(stderr, "caustics-cache: error: %s\n", ok.error().message.c_str());
            return 1;
        }
    }
    std::string token;
    if (options.token_file) {
        auto read = caustics::config::read_token_file(*options.token_file);
        if (!read) {
            std::fprintf(stderr, "caustics-cache: error: %s\n", read.error().message.c_str());
            return 1;
        }
        token = std::move(*read);
    }
    auto backend = options.db ? caustics::cli::open_db_backend(*options.db, writable)
                              : caustics::cli::open_server_backend(*options.server, token);
    if (!backend) {
        std::fprintf(stderr, "caustics-cache: error: %s\n", backend.error().message.c_str());
        return 1;
    }
    auto& b = **backend;
    if (command.name == "ls")
        return caustics::cli::run_ls(b, command, std::cout, std::cerr);
    if (command.name == "show")
        return caustics::cli::run_show(b, command, std::cout, std::cerr);
    if (command.name == "stats")
        return caustics::cli::run_stats(b, command, std::cout, std::cerr);
    if (command.name == "verify")
        return caustics::cli::run_verify(b, command, std::cout, std::cerr);
    if (command.name == "evict")
        return caustics::cli::run_evict(b, command, std::cout, std::cerr);
    return caustics::cli::run_export(b, command, std::cout, std::cerr);
}
