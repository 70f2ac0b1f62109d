// SPDX-License-Identifier: Apache-2.0
#include "client/cli/cache_jobs.h"

#include <cstdio>
#include <vector>

#include "client/cli/cache_commands.h"
#include "client/cli/cache_format.h"
#include "client/cli/cache_json.h"
#include "server/store/db_lock.h"
#include "server/store/sqlite_store.h"

namespace caustics::cli {
namespace {

bool unfinished(const store::JobRecord& job) {
    return job.state == store::JobState::queued || job.state == store::JobState::running;
}

Result<std::unique_ptr<store::SqliteStore>> open_store(const std::filesystem::path& db,
                                                       bool writable) {
    store::OpenOptions options;
    options.read_only = !writable;
    options.create = false;
    return store::SqliteStore::open(db, options);
}

// Returns the job whose key is `text` (32 hex digits or a unique prefix of >= 4).
Result<table::TableKey> resolve_job_key(const std::vector<store::JobRecord>& jobs,
                                        const std::string& text) {
    std::string prefix;
    for (char c : text)
        prefix.push_back(static_cast<char>(c >= 'A' && c <= 'F' ? c - 'A' + 'a' : c));
    const bool hex = prefix.find_first_not_of("0123456789abcdef") == std::string::npos;
    if (prefix.size() < 4 || prefix.size() > 32 || !hex)
        return fail(ErrorCode::invalid_argument,
                    "'" + text + "' is not a job key (32 hex digits, or a unique prefix of 4 "
                    "or more)");
    std::vector<table::TableKey> matches;
    for (const auto& job : jobs)
        if (store::key_to_hex(job.key).starts_with(prefix))
            matches.push_back(job.key);
    if (matches.empty())
        return fail(ErrorCode::not_found, "no job with key " + prefix + "...");
    if (matches.size() > 1)
        return fail(ErrorCode::invalid_argument,
                    "job key prefix " + prefix + " is ambiguous; give more digits");
    return matches.front();
}

int list(const std::filesystem::path& db, const JobsCommand& command, std::ostream& out,
         std::ostream& err) {
    auto opened = open_store(db, false);
    if (!opened)
        return report_error(err, opened.error());
    auto jobs = (*opened)->list_jobs();
    if (!jobs)
        return report_error(err, jobs.error());
    auto in_use = store::DbLock::in_use(db);
    if (!in_use)
        return report_error(err, in_use.error());
    const std::int64_t now = unix_now();
    if (command.json) {
        Json rows = Json::array();
        for (const auto& j : *jobs)
            rows.push_back({{"key", store::key_to_hex(j.key)},
                            {"state", std::string(store::job_state_name(j.state))},
                            {"attempts", j.attempts},
                            {"progress", j.progress},
                            {"created_at", j.created_at},
                            {"started_at", j.started_at},
                            {"error", j.error},
                            {"stale", unfinished(j) && !*in_use}});
        out << Json{{"db_in_use", *in_use}, {"jobs", rows}}.dump(2) << '\n';
        return 0;
    }
    std::size_t open_jobs = 0;
    out << "jobs in db " << db.string() << ": " << jobs->size() << '\n';
    for (const auto& j : *jobs) {
        open_jobs += unfinished(j) ? 1 : 0;
        char progress[16];
        std::snprintf(progress, sizeof progress, "%3.0f%%", j.progress * 100.0);
        out << "  " << store::key_to_hex(j.key) << "  " << store::job_state_name(j.state)
            << "  attempts " << j.attempts << "  " << progress << "  created "
            << format_age(now - j.created_at) << " ago";
        if (!j.error.empty())
            out << "  error: " << j.error;
        out << '\n';
    }
    if (open_jobs > 0)
        out << (*in_use ? "the DB is in use by a live process (a server or render): its "
                          "unfinished jobs may be running\n"
                        : "no live process holds the DB: its unfinished jobs are stale "
                          "(drop them with jobs --drop --stale)\n");
    return 0;
}

int drop(const std::filesystem::path& db, const JobsCommand& command, std::ostream& out,
         std::ostream& err) {
    // --stale: no process may start using the DB while the rows are judged and dropped.
    std::optional<store::DbLock> lock;
    if (command.drop_stale) {
        auto taken = store::DbLock::acquire(db, store::LockMode::exclusive);
        if (!taken)
            return report_error(err, Error{ErrorCode::io_error,
                                           taken.error().message +
                                               ": its unfinished jobs may be live; stop it, "
                                               "or drop one by KEY"});
        lock.emplace(std::move(*taken));
    }
    auto opened = open_store(db, true);
    if (!opened)
        return report_error(err, opened.error());
    auto jobs = (*opened)->list_jobs();
    if (!jobs)
        return report_error(err, jobs.error());
    std::vector<table::TableKey> doomed;
    if (command.drop_stale) {
        for (const auto& j : *jobs)
            if (unfinished(j))
                doomed.push_back(j.key);
    } else {
        auto key = resolve_job_key(*jobs, *command.drop);
        if (!key)
            return report_error(err, key.error());
        doomed.push_back(*key);
    }
    for (const auto& key : doomed) {
        auto dropped = (*opened)->delete_job(key);
        if (!dropped)
            return report_error(err, dropped.error());
        out << "dropped job " << store::key_to_hex(key) << '\n';
    }
    if (command.drop_stale)
        out << "dropped " << doomed.size() << " stale job" << (doomed.size() == 1 ? "" : "s")
            << '\n';
    return 0;
}

}  // namespace

int run_jobs(const std::filesystem::path& db, const JobsCommand& command, std::ostream& out,
             std::ostream& err) {
    if (command.drop || command.drop_stale)
        return drop(db, command, out, err);
    return list(db, command, out, err);
}

}  // namespace caustics::cli
