// SPDX-License-Identifier: Apache-2.0
// The subcommands of `caustics-cache` (CONTRACT.md), each on a CacheBackend. They print
// results to `out` and errors ("caustics-cache: error: ...") to `err`, and return the
// exit status: 0 success, 1 failure (I/O, unknown key, a table failing verify).
#pragma once

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "client/cli/cache_backend.h"

namespace caustics::cli {

// A parsed command line, less the backend choice.
struct CacheCommand {
    std::string name;               // ls | show | stats | verify | evict | export
    std::vector<std::string> args;  // positional arguments after the name (a KEY)
    bool json = false;              // --json: machine-readable output
    bool dry_run = false;           // evict --dry-run
    std::optional<std::int64_t> older_than;  // evict --older-than, seconds
    std::optional<std::string> csv;          // export --csv OUT.csv
};

// Returns the key spelled by `text`: 32 hex digits, or a unique prefix of at least 4 hex
// digits of a stored key. Fails invalid_argument (malformed, ambiguous prefix) or
// not_found (no stored key has that prefix).
Result<table::TableKey> resolve_key(CacheBackend& backend, std::string_view text);

// A KEY argument, resolved, and the row stored under it.
struct KeyedRow {
    table::TableKey key{};
    std::optional<TableRow> row;  // nullopt: gone since the key was resolved
};

// Returns resolve_key(text) and its row (backend.find_table). Fails as those two do.
Result<KeyedRow> find_keyed_row(CacheBackend& backend, std::string_view text);

// Returns the not_found Error "no table <32 hex digits>".
Error no_table_error(const table::TableKey& key);

// Prints "caustics-cache: error: MESSAGE" to `err`; returns 1 (the exit status).
int report_error(std::ostream& err, const Error& error);

// ls: tables grouped by mesh hash (tables, light, chain, entries, size, age).
int run_ls(CacheBackend& backend, const CacheCommand& command, std::ostream& out,
           std::ostream& err);
// show KEY: every field of one table row, and its parameters.
int run_show(CacheBackend& backend, const CacheCommand& command, std::ostream& out,
             std::ostream& err);
// stats: the persistent counters and the store totals.
int run_stats(CacheBackend& backend, const CacheCommand& command, std::ostream& out,
              std::ostream& err);
// verify [KEY]: checks one table or all; exit 1 when any fails.
int run_verify(CacheBackend& backend, const CacheCommand& command, std::ostream& out,
               std::ostream& err);
// evict KEY | evict --older-than DURATION, both with --dry-run.
int run_evict(CacheBackend& backend, const CacheCommand& command, std::ostream& out,
              std::ostream& err);
// export KEY --csv OUT.csv: the table's entries in the caustics-bounds CSV columns,
// written to a temporary file and renamed into place (no partial file on failure).
int run_export(CacheBackend& backend, const CacheCommand& command, std::ostream& out,
               std::ostream& err);

} // namespace caustics::cli
