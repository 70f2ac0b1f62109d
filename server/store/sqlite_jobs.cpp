// SPDX-License-Identifier: Apache-2.0
// SqliteStore: precompute job rows (the server's durable to-do list).
#include <algorithm>
#include <string>

#include "server/store/sqlite_store_impl.h"

namespace caustics::store {
namespace {

JobRecord read_job_row(const sqlite::Statement& stmt) {
    JobRecord j;
    j.key = stmt.column_hash(0);
    j.state = static_cast<JobState>(stmt.column_int(1));
    const auto spec = stmt.column_blob(2);
    j.spec.assign(spec.begin(), spec.end());
    j.created_at = stmt.column_int(3);
    j.started_at = stmt.column_int(4);
    j.finished_at = stmt.column_int(5);
    j.progress = stmt.column_double(6);
    j.attempts = static_cast<std::uint32_t>(stmt.column_int(7));
    j.error = stmt.column_text(8);
    return j;
}

Result<std::vector<MeshHash>> read_job_meshes(sqlite::Connection& db, const TableKey& key) {
    return read_mesh_links(
        db, "SELECT mesh_hash FROM job_meshes WHERE job_key = ? ORDER BY position", key);
}

// Returns the jobs selected by `sql` (k_select_jobs + a condition), with their meshes.
Result<std::vector<JobRecord>> load_jobs(sqlite::Connection& db, const char* sql,
                                         const TableKey* key) {
    std::vector<JobRecord> out;
    {
        CAUSTICS_TRY_ASSIGN(auto stmt, db.prepare(sql));
        if (key)
            stmt.bind_blob(1, *key);
        for (;;) {
            CAUSTICS_TRY_ASSIGN(const bool row, stmt.step());
            if (!row)
                break;
            out.push_back(read_job_row(stmt));
        }
    }
    for (JobRecord& job : out) {
        CAUSTICS_TRY_ASSIGN(job.mesh_hashes, read_job_meshes(db, job.key));
    }
    return out;
}

constexpr const char* k_job_by_key =
    "SELECT key, state, spec, created_at, started_at, finished_at, progress, attempts, "
    "error FROM jobs WHERE key = ?";

Result<std::optional<JobRecord>> load_job(sqlite::Connection& db, const TableKey& key) {
    CAUSTICS_TRY_ASSIGN(auto jobs, load_jobs(db, k_job_by_key, &key));
    if (jobs.empty())
        return std::optional<JobRecord>();
    return std::optional<JobRecord>(std::move(jobs.front()));
}

std::string key_text(const TableKey& key) { return "job " + key_to_hex(key); }

}  // namespace

Result<EnqueueResult> SqliteStore::enqueue_job(const JobRecord& job) {
    const std::int64_t now = m_impl->now();
    return m_impl->write("enqueue a job", [&](sqlite::Connection& db) -> Result<EnqueueResult> {
        CAUSTICS_TRY_ASSIGN(auto existing, load_job(db, job.key));
        if (existing && (existing->state == JobState::queued ||
                         existing->state == JobState::running)) {
            CAUSTICS_TRY(add_stat_in(db, Statistic::job_coalesced, 1));
            return EnqueueResult{std::move(*existing), false};
        }
        CAUSTICS_TRY(delete_job_in(db, job.key));
        JobRecord row;
        row.key = job.key;
        row.state = JobState::queued;
        row.spec = job.spec;
        row.mesh_hashes = job.mesh_hashes;
        row.created_at = now;
        CAUSTICS_TRY_ASSIGN(auto insert,
                            db.prepare("INSERT INTO jobs(key, state, spec, created_at, "
                                       "started_at, finished_at, progress, attempts, error) "
                                       "VALUES(?, 1, ?, ?, 0, 0, 0, 0, '')"));
        insert.bind_blob(1, row.key).bind_blob(2, row.spec).bind(3, now);
        CAUSTICS_TRY(insert.run());
        for (std::size_t k = 0; k < row.mesh_hashes.size(); ++k) {
            CAUSTICS_TRY_ASSIGN(auto link, db.prepare("INSERT INTO job_meshes(job_key, "
                                                      "position, mesh_hash) VALUES(?, ?, ?)"));
            link.bind_blob(1, row.key)
                .bind(2, static_cast<std::int64_t>(k))
                .bind_blob(3, row.mesh_hashes[k].bytes);
            CAUSTICS_TRY(link.run());
        }
        CAUSTICS_TRY(add_stat_in(db, Statistic::job_queued, 1));
        return EnqueueResult{std::move(row), true};
    });
}

Result<void> SqliteStore::start_job(const TableKey& key) {
    const std::int64_t now = m_impl->now();
    return m_impl->write("start a job", [&](sqlite::Connection& db) -> Result<void> {
        CAUSTICS_TRY_ASSIGN(auto job, load_job(db, key));
        if (!job)
            return fail(ErrorCode::not_found, key_text(key) + ": no such job");
        if (job->state != JobState::queued)
            return fail(ErrorCode::invalid_argument,
                        key_text(key) + " is " + std::string(job_state_name(job->state)) +
                            ", not queued");
        CAUSTICS_TRY_ASSIGN(auto stmt, db.prepare("UPDATE jobs SET state = 2, started_at = ?, "
                                                  "attempts = attempts + 1, progress = 0 "
                                                  "WHERE key = ?"));
        stmt.bind(1, now).bind_blob(2, key);
        return stmt.run();
    });
}

Result<void> SqliteStore::set_job_progress(const TableKey& key, double progress) {
    const double p = std::clamp(progress, 0.0, 1.0);
    return m_impl->write("record job progress", [&](sqlite::Connection& db) -> Result<void> {
        CAUSTICS_TRY_ASSIGN(auto stmt, db.prepare("UPDATE jobs SET progress = ? WHERE key = ? "
                                                  "AND state = 2"));
        stmt.bind(1, p).bind_blob(2, key);
        CAUSTICS_TRY(stmt.run());
        if (db.changes() == 0)
            return fail(ErrorCode::not_found, key_text(key) + ": no running job");
        return {};
    });
}

Result<void> SqliteStore::fail_job(const TableKey& key, std::string_view error) {
    const std::int64_t now = m_impl->now();
    return m_impl->write("fail a job", [&](sqlite::Connection& db) -> Result<void> {
        CAUSTICS_TRY_ASSIGN(auto stmt, db.prepare("UPDATE jobs SET state = 4, finished_at = ?, "
                                                  "error = ? WHERE key = ?"));
        stmt.bind(1, now).bind_text(2, error).bind_blob(3, key);
        CAUSTICS_TRY(stmt.run());
        if (db.changes() == 0)
            return fail(ErrorCode::not_found, key_text(key) + ": no such job");
        return add_stat_in(db, Statistic::job_failed, 1);
    });
}

Result<std::optional<JobRecord>> SqliteStore::find_job(const TableKey& key) {
    return m_impl->read([&](sqlite::Connection& db) { return load_job(db, key); });
}

Result<std::vector<JobRecord>> SqliteStore::list_jobs() {
    return m_impl->read([&](sqlite::Connection& db) {
        return load_jobs(db,
                         "SELECT key, state, spec, created_at, started_at, finished_at, "
                         "progress, attempts, error FROM jobs ORDER BY created_at, key",
                         nullptr);
    });
}

Result<std::vector<JobRecord>> SqliteStore::recover_jobs() {
    return m_impl->write("recover jobs", [&](sqlite::Connection& db)
                                             -> Result<std::vector<JobRecord>> {
        CAUSTICS_TRY(db.exec("UPDATE jobs SET state = 1, progress = 0 WHERE state = 2"));
        CAUSTICS_TRY(add_stat_in(db, Statistic::job_restarted, db.changes()));
        return load_jobs(db,
                         "SELECT key, state, spec, created_at, started_at, finished_at, "
                         "progress, attempts, error FROM jobs WHERE state = 1 ORDER BY "
                         "created_at, key",
                         nullptr);
    });
}

Result<bool> SqliteStore::delete_job(const TableKey& key) {
    return m_impl->write("delete a job", [&](sqlite::Connection& db) -> Result<bool> {
        CAUSTICS_TRY(delete_job_in(db, key));
        return db.changes() > 0;
    });
}

Result<void> delete_job_in(sqlite::Connection& db, const TableKey& key) {
    CAUSTICS_TRY_ASSIGN(auto stmt, db.prepare("DELETE FROM jobs WHERE key = ?"));
    stmt.bind_blob(1, key);
    return stmt.run();
}

} // namespace caustics::store
