// SPDX-License-Identifier: Apache-2.0
// `caustics-cache --db PATH jobs [--drop KEY | --drop --stale]`: the precompute job rows
// of a DB file, offline (README "Cache maintenance"). A job row whose process died
// (a render or server killed mid-precompute) stays queued/running; it is stale exactly
// when no live process holds the DB (store::DbLock), and only then may --stale drop it.
#pragma once

#include <filesystem>
#include <optional>
#include <ostream>
#include <string>

namespace caustics::cli {

struct JobsCommand {
    std::optional<std::string> drop;  // KEY (32 hex digits or a unique prefix of >= 4)
    bool drop_stale = false;          // --drop --stale
    bool json = false;
};

// Lists the job rows of `db` (read-only open; creates nothing), or drops one row or every
// unfinished row (writable open; --stale only under an exclusive DB lock, else exit 1
// "in use"). Prints to `out`, errors to `err`; returns the exit status (0 or 1).
int run_jobs(const std::filesystem::path& db, const JobsCommand& command, std::ostream& out,
             std::ostream& err);

}  // namespace caustics::cli
