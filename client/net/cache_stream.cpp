// SPDX-License-Identifier: Apache-2.0
// The streaming calls of CacheClient: WatchJob (re-watch by key) and StreamTable (resume
// at the first missing band).
#include <algorithm>
#include <vector>

#include "client/net/cache_client.h"
#include "client/net/client_impl.h"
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
    const table::TableKey& key, const std::function<void(const JobUpdate&)>& on_update) {
    v1::WatchJobRequest request;
    request.set_table_key(key_bytes(key));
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
            }
            grpc::Status status = reader->Finish();
            if (status.ok() && !finished)  // ended without a final state: watch again
                return grpc::Status(grpc::StatusCode::UNAVAILABLE,
                                    "progress stream ended before the job did");
            return status;
        }));
    return last;
}

Result<table::Table> CacheClient::fetch_table(
    const table::TableKey& key,
    const std::function<void(std::uint32_t, std::uint32_t)>& on_band) {
    std::vector<std::uint8_t> bytes;
    std::uint32_t next_band = 0;
    std::uint32_t band_count = 0;  // 0 until the first band arrives
    std::uint64_t total_bytes = 0;
    const std::string key_text = key_bytes(key);
    CAUSTICS_TRY(m_impl->with_retries(
        "StreamTable", m_impl->m_options.stream_timeout,
        [&](grpc::ClientContext& ctx, bool& progressed) {
            v1::StreamTableRequest request;
            request.set_table_key(key_text);
            request.set_first_band(next_band);
            if (next_band > 0) {
                std::lock_guard lock(m_impl->m_mutex);
                ++m_impl->m_stats.stream_resumes;
                m_impl->m_stats.last_resume_band = next_band;
            }
            auto reader = m_impl->m_stub->StreamTable(&ctx, request);
            v1::TableBand band;
            while (reader->Read(&band)) {
                if (band.table_key() != key_text)
                    return data_loss(ctx, "a band of another table arrived");
                if (band_count == 0) {
                    band_count = band.band_count();
                    total_bytes = band.total_bytes();
                    if (band_count == 0 || total_bytes > m_impl->m_options.max_table_bytes)
                        return data_loss(ctx, "the server announced " +
                                                  std::to_string(band_count) + " bands, " +
                                                  std::to_string(total_bytes) + " bytes");
                    bytes.reserve(total_bytes);
                }
                if (band.band_count() != band_count || band.total_bytes() != total_bytes ||
                    band.band_index() != next_band || band.offset() != bytes.size() ||
                    band.data().size() > total_bytes - bytes.size() ||
                    (band.data().empty() && total_bytes > 0))
                    return data_loss(ctx, "band " + std::to_string(band.band_index()) +
                                              " is out of order or inconsistent (expected band " +
                                              std::to_string(next_band) + " at offset " +
                                              std::to_string(bytes.size()) + ")");
                bytes.insert(bytes.end(), band.data().begin(), band.data().end());
                ++next_band;
                progressed = true;
                {
                    std::lock_guard lock(m_impl->m_mutex);
                    ++m_impl->m_stats.bands_received;
                    m_impl->m_stats.table_bytes += band.data().size();
                    // The gRPC message prefix (flag + u32 length) precedes each message.
                    m_impl->m_stats.wire_bytes += band.ByteSizeLong() + 5;
                }
                if (on_band)
                    on_band(next_band, band_count);
            }
            grpc::Status status = reader->Finish();
            // Every band arrived: a status lost with the connection (server killed after
            // the last band) is no reason to ask for bands past the end (OUT_OF_RANGE);
            // the table's checksum below decides (issue 14 soak).
            if (band_count > 0 && next_band == band_count)
                return grpc::Status::OK;
            if (status.ok() && (band_count == 0 || next_band < band_count))
                // The stream ended early without an error: resume from the next band.
                return grpc::Status(grpc::StatusCode::UNAVAILABLE,
                                    "table stream ended after band " +
                                        std::to_string(next_band) + " of " +
                                        std::to_string(band_count));
            return status;
        }));
    if (bytes.size() != total_bytes)
        return fail(ErrorCode::io_error, m_impl->prefix("StreamTable") + "received " +
                                             std::to_string(bytes.size()) + " of " +
                                             std::to_string(total_bytes) + " bytes");
    auto table = table::deserialize(bytes);
    if (!table)
        return fail(ErrorCode::io_error, m_impl->prefix("StreamTable") + "table " +
                                             short_key(key) +
                                             " does not decode: " + table.error().message);
    if (table->header().key != key)
        return fail(ErrorCode::io_error, m_impl->prefix("StreamTable") + "asked for table " +
                                             short_key(key) + ", got " +
                                             short_key(table->header().key));
    std::lock_guard lock(m_impl->m_mutex);
    ++m_impl->m_stats.tables_fetched;
    return std::move(*table);
}

}  // namespace caustics::net
