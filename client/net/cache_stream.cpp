// SPDX-License-Identifier: Apache-2.0
// The streaming calls of CacheClient: WatchJob (re-watch by key) and StreamTable (resume
// at the first missing band; stream_table, shared with AdminClient::inspect_fetch).
#include <algorithm>
#include <vector>

#include "client/net/band_assembly.h"
#include "client/net/cache_client.h"
#include "client/net/client_impl.h"
#include "common/table/key_text.h"
#include "common/table/table_io.h"

namespace caustics::net {
namespace {

RemoteJobPhase phase_of(v1::JobState state) {
    switch (state) {
    case v1::JOB_STATE_RUNNING: return RemoteJobPhase::running;
    case v1::JOB_STATE_SUCCEEDED: return RemoteJobPhase::succeeded;
    case v1::JOB_STATE_FAILED: return RemoteJobPhase::failed;
    case v1::JOB_STATE_INTERRUPTED: return RemoteJobPhase::interrupted;
    default: return RemoteJobPhase::queued;
    }
}

bool is_terminal(RemoteJobPhase phase) {
    return phase == RemoteJobPhase::succeeded || phase == RemoteJobPhase::failed ||
           phase == RemoteJobPhase::interrupted;
}

// A status that ends an attempt without retry (inconsistent data from the server).
grpc::Status data_loss(grpc::ClientContext& ctx, std::string message) {
    ctx.TryCancel();
    return grpc::Status(grpc::StatusCode::DATA_LOSS, std::move(message));
}

}  // namespace

Result<JobUpdate> CacheClient::watch_job(
    const table::TableKey& key, const std::function<void(const JobUpdate&)>& on_update,
    const std::function<bool()>& stop) {
    v1::WatchJobRequest request;
    request.set_table_key(codec::key_bytes(key));
    JobUpdate last;
    bool finished = false;
    CAUSTICS_TRY(m_impl->with_retries(
        "WatchJob", m_impl->m_options.watch_timeout,
        [&](grpc::ClientContext& ctx, bool& progressed) {
            auto reader = m_impl->m_stub->WatchJob(&ctx, request);
            v1::JobProgress message;
            while (reader->Read(&message)) {
                progressed = true;
                last.phase = phase_of(message.state());
                last.triangles_done = message.triangles_done();
                last.triangles_total = message.triangles_total();
                last.elapsed_ms = message.elapsed_ms();
                last.queue_position = message.queue_position();
                last.error = message.error_message();
                if (on_update)
                    on_update(last);
                if (is_terminal(last.phase))
                    finished = true;
                if (!finished && stop && stop()) {
                    ctx.TryCancel();  // the caller has what it waited for
                    while (reader->Read(&message)) {
                    }
                    (void)reader->Finish();
                    return grpc::Status::OK;
                }
            }
            grpc::Status status = reader->Finish();
            if (status.ok() && !finished)  // ended without a final state: watch again
                return grpc::Status(grpc::StatusCode::UNAVAILABLE,
                                    "progress stream ended before the job did");
            return status;
        }));
    return last;
}

Result<table::Table> stream_table(CacheClient::Impl& impl, const table::TableKey& key,
                                  bool inspect,
                                  const std::function<void(std::uint32_t, std::uint32_t)>& on_band) {
    BandAssembly assembly(key, impl.m_options.max_table_bytes);
    CAUSTICS_TRY(impl.with_retries(
        "StreamTable", impl.m_options.stream_timeout,
        [&](grpc::ClientContext& ctx, bool& progressed) {
            v1::StreamTableRequest request;
            request.set_table_key(codec::key_bytes(key));
            request.set_first_band(assembly.next_band());
            request.set_inspect(inspect);
            if (assembly.next_band() > 0) {
                std::lock_guard lock(impl.m_mutex);
                ++impl.m_stats.stream_resumes;
                impl.m_stats.last_resume_band = assembly.next_band();
            }
            auto reader = impl.m_stub->StreamTable(&ctx, request);
            v1::TableBand band;
            while (reader->Read(&band)) {
                if (std::string problem = assembly.accept(band); !problem.empty())
                    return data_loss(ctx, std::move(problem));
                progressed = true;
                {
                    std::lock_guard lock(impl.m_mutex);
                    ++impl.m_stats.bands_received;
                    impl.m_stats.table_bytes += band.data().size();
                    // The gRPC message prefix (flag + u32 length) precedes each message.
                    impl.m_stats.wire_bytes += band.ByteSizeLong() + 5;
                }
                if (on_band)
                    on_band(assembly.next_band(), assembly.band_count());
            }
            grpc::Status status = reader->Finish();
            // Every band arrived: a status lost with the connection (server killed after
            // the last band) is no reason to ask for bands past the end (OUT_OF_RANGE);
            // the table's checksum below decides (issue 14 soak).
            if (assembly.complete())
                return grpc::Status::OK;
            if (status.ok())
                // The stream ended early without an error: resume from the next band.
                return grpc::Status(grpc::StatusCode::UNAVAILABLE,
                                    "table stream ended after band " +
                                        std::to_string(assembly.next_band()) + " of " +
                                        std::to_string(assembly.band_count()));
            return status;
        }));
    auto table = table::deserialize(assembly.bytes());
    if (!table)
        return fail(ErrorCode::io_error, impl.prefix("StreamTable") + "table " +
                                             table::short_key(key) +
                                             " does not decode: " + table.error().message);
    if (table->header().key != key)
        return fail(ErrorCode::io_error, impl.prefix("StreamTable") + "asked for table " +
                                             table::short_key(key) + ", got " +
                                             table::short_key(table->header().key));
    return std::move(*table);
}

Result<table::Table> CacheClient::fetch_table(
    const table::TableKey& key,
    const std::function<void(std::uint32_t, std::uint32_t)>& on_band) {
    CAUSTICS_TRY_ASSIGN(table::Table table, stream_table(*m_impl, key, false, on_band));
    std::lock_guard lock(m_impl->m_mutex);
    ++m_impl->m_stats.tables_fetched;
    return table;
}

}  // namespace caustics::net
