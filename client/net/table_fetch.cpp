// SPDX-License-Identifier: Apache-2.0
#include "client/net/table_fetch.h"

#include <chrono>
#include <memory>
#include <set>

#include "common/table/key_text.h"
#include "common/util/progress.h"

namespace caustics::net {
namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string label_of(const bounds::TablePlan& request) {
    return std::string(scene::chain_name(request.chain)) + " light " +
           std::to_string(request.light_index) + " receiver " +
           std::to_string(request.receiver.index);
}

void say(const FetchOptions& options, const std::string& line) {
    if (options.note)
        options.note(line);
}

// Follows the job of `request` with a progress bar (created once the total is known).
Result<void> wait_for_job(CacheClient& client, const bounds::TablePlan& request,
                          const FetchOptions& options) {
    std::unique_ptr<ProgressBar> bar;
    std::uint64_t shown = 0;
    CAUSTICS_TRY_ASSIGN(
        const JobUpdate last,
        client.watch_job(request.key, [&](const JobUpdate& update) {
            if (!bar && update.triangles_total > 0)
                bar = std::make_unique<ProgressBar>("precompute " + label_of(request),
                                                    update.triangles_total, options.progress);
            if (bar && update.triangles_done > shown) {
                bar->advance(update.triangles_done - shown);
                shown = update.triangles_done;
            }
        }));
    if (bar)
        bar->finish();
    if (last.phase == RemoteJobPhase::succeeded)
        return {};
    if (last.phase == RemoteJobPhase::failed)
        return fail(ErrorCode::invalid_argument, "server " + client.target() +
                                                     ": precompute of table " +
                                                     table::short_key(request.key) + " (" +
                                                     label_of(request) +
                                                     ") failed: " + last.error);
    return fail(ErrorCode::io_error, "server " + client.target() + ": precompute of table " +
                                         table::short_key(request.key) +
                                         " was interrupted (server shutting down)");
}

// Uploads those of `needed` (indices into requests.meshes) that the server lacks.
Result<void> upload_missing(CacheClient& client, const SceneRequests& requests,
                            const std::set<std::size_t>& needed, const FetchOptions& options,
                            FetchReport& r) {
    if (needed.empty())
        return {};
    std::vector<scene::MeshHash> hashes;
    for (std::size_t m : needed)
        hashes.push_back(requests.meshes[m].hash);
    r.meshes_checked += hashes.size();
    CAUSTICS_TRY_ASSIGN(const std::vector<scene::MeshHash> missing,
                        client.missing_meshes(hashes));
    const std::set<scene::MeshHash> missing_set(missing.begin(), missing.end());
    for (std::size_t m : needed) {
        const MeshToSend& mesh = requests.meshes[m];
        if (!missing_set.count(mesh.hash))
            continue;
        say(options, "uploading mesh " + mesh.hash.to_hex().substr(0, table::k_log_key_digits) + " (" +
                         std::to_string(mesh.mesh->triangle_count()) + " triangles, " +
                         std::to_string(mesh.canonical_bytes) + " bytes)");
        CAUSTICS_TRY(client.upload_mesh(mesh.hash, *mesh.mesh));
    }
    return {};
}

}  // namespace

Result<table::Table> adopt_table(table::Table table, const bounds::TablePlan& request) {
    const table::TableHeader& header = table.header();
    if (header.key != request.key)
        return fail(ErrorCode::invalid_argument, "table " + table::short_key(header.key) +
                                                     " is not the requested " +
                                                     table::short_key(request.key));
    const auto objects = header.tuples.objects();
    bool same = objects.size() == request.objects.size() && header.chain == request.chain;
    for (std::size_t k = 0; same && k < objects.size(); ++k)
        same = objects[k].object == request.objects[k].object_id &&
               objects[k].triangle_count == request.objects[k].triangle_count;
    if (!same || header.res != static_cast<std::uint32_t>(request.grid_resolution))
        return fail(ErrorCode::invalid_argument,
                    "table " + table::short_key(header.key) +
                        ": its chain, grid or tuple space (object ids, triangle counts) "
                        "differs from the scene's");
    const std::uint32_t light = request.light_index;
    const std::uint32_t receiver = request.receiver.index;
    if (header.light == light && header.receiver == receiver)
        return table;
    table::TableHeader adopted = header;
    adopted.light = light;
    adopted.receiver = receiver;
    const auto copy = [](auto span) { return std::vector(span.begin(), span.end()); };
    return table::Table::make(std::move(adopted), copy(table.cell_offsets()),
                              copy(table.tuples()), copy(table.tuples2()),
                              copy(table.bounds()));
}

Result<std::vector<table::Table>> fetch_scene_tables(CacheClient& client,
                                                     const SceneRequests& requests,
                                                     const FetchOptions& options,
                                                     FetchReport* report) {
    const auto start = std::chrono::steady_clock::now();
    FetchReport local;
    FetchReport& r = report ? *report : local;
    const ClientStats before = client.stats();

    // 1. Which tables the server lacks: only their meshes are needed.
    std::set<std::size_t> meshes_needed;
    for (const bounds::TablePlan& request : requests.tables) {
        CAUSTICS_TRY_ASSIGN(const RemoteTableInfo info, client.table_info(request.key));
        if (info.state != RemoteTableState::complete)
            for (const bounds::PlanObject& object : request.objects)
                meshes_needed.insert(requests.mesh_index(object.mesh_hash));
    }
    // 2. Upload only the meshes the server lacks.
    CAUSTICS_TRY(upload_missing(client, requests, meshes_needed, options, r));
    // 3. Request every table (a hit or a miss is counted by the server), then wait for
    //    the jobs of the misses.
    std::vector<PrecomputeTicket> tickets;
    for (const bounds::TablePlan& request : requests.tables) {
        auto requested = client.request_precompute(request);
        if (!requested && requested.error().code == ErrorCode::not_found) {
            // A mesh went missing since step 1 (the table was evicted meanwhile).
            std::set<std::size_t> needed;
            for (const bounds::PlanObject& object : request.objects)
                needed.insert(requests.mesh_index(object.mesh_hash));
            CAUSTICS_TRY(upload_missing(client, requests, needed, options, r));
            requested = client.request_precompute(request);
        }
        CAUSTICS_TRY_ASSIGN(PrecomputeTicket ticket, std::move(requested));
        say(options, "table " + table::short_key(request.key) + " (" + label_of(request) + "): " +
                         (ticket.complete ? std::string("cached")
                                          : "precomputing on the server (job " +
                                                std::to_string(ticket.job_id) +
                                                (ticket.coalesced ? ", shared" : "") + ")"));
        if (ticket.complete)
            ++r.hits;
        tickets.push_back(ticket);
    }
    const auto wait_start = std::chrono::steady_clock::now();
    for (std::size_t k = 0; k < tickets.size(); ++k) {
        if (tickets[k].complete)
            continue;
        CAUSTICS_TRY(wait_for_job(client, requests.tables[k], options));
        ++r.computed;
        if (tickets[k].coalesced)
            ++r.coalesced;
    }
    r.wait_seconds += seconds_since(wait_start);
    // 4. Stream the tables.
    const auto fetch_start = std::chrono::steady_clock::now();
    std::vector<table::Table> tables;
    for (std::size_t k = 0; k < requests.tables.size(); ++k) {
        const bounds::TablePlan& request = requests.tables[k];
        if (!tickets[k].complete && options.computed_here) {
            if (std::optional<table::Table> here = options.computed_here(request.key)) {
                CAUSTICS_TRY_ASSIGN(table::Table adopted,
                                    adopt_table(std::move(*here), request));
                tables.push_back(std::move(adopted));
                ++r.handed_over;
                continue;
            }
        }
        std::unique_ptr<ProgressBar> bar;
        std::uint32_t shown = 0;
        CAUSTICS_TRY_ASSIGN(
            table::Table fetched,
            client.fetch_table(request.key, [&](std::uint32_t done, std::uint32_t total) {
                if (!bar)
                    bar = std::make_unique<ProgressBar>("fetch " + label_of(request), total,
                                                        options.progress);
                bar->advance(done - shown);
                shown = done;
            }));
        if (bar)
            bar->finish();
        CAUSTICS_TRY_ASSIGN(table::Table adopted, adopt_table(std::move(fetched), request));
        tables.push_back(std::move(adopted));
    }
    r.fetch_seconds += seconds_since(fetch_start);
    const ClientStats after = client.stats();
    r.tables += tables.size();
    r.meshes_uploaded += after.meshes_uploaded - before.meshes_uploaded;
    r.upload_bytes += after.upload_bytes - before.upload_bytes;
    r.table_bytes += after.table_bytes - before.table_bytes;
    r.stream_resumes += after.stream_resumes - before.stream_resumes;
    r.seconds += seconds_since(start);
    return tables;
}

}  // namespace caustics::net
