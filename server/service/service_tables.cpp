// SPDX-License-Identifier: Apache-2.0
// CacheServiceImpl: table read handlers (GetTableInfo, StreamTable, ListTables,
// InspectTable); the maintenance ones are in service_admin.cpp.
#include <algorithm>
#include <chrono>

#include <fmt/format.h>

#include "server/service/cache_service.h"
#include "server/service/convert.h"
#include "server/service/status.h"

namespace caustics::service {
namespace {

using grpc::Status;
using grpc::StatusCode;

}  // namespace

Status CacheServiceImpl::GetTableInfo(grpc::ServerContext* context,
                                      const v1::GetTableInfoRequest* request,
                                      v1::TableInfo* response) {
    return guarded("GetTableInfo", [&]() -> Status {
        if (Status s = check_token(*context, m_limits.token); !s.ok())
            return s;
        const auto key = key_from_bytes(request->table_key(), "GetTableInfo: table_key");
        if (!key)
            return to_status(key.error());
        const auto st = m_core.table_status(*key);
        if (!st)
            return to_status(st.error());
        if (st->record) {
            record_to_info(*st->record, response);
            return Status::OK;
        }
        response->set_table_key(key_bytes(*key));
        response->set_table_format_version(table::k_table_format_version);
        switch (st->state) {
        case TableState::pending:
            response->set_state(v1::TABLE_STATE_PENDING);
            if (st->job && !jobs::is_terminal(st->job->phase))
                response->set_job_id(st->job->id);
            break;
        case TableState::failed:
            response->set_state(v1::TABLE_STATE_FAILED);
            response->set_error_message(st->error);
            break;
        case TableState::absent:
        case TableState::complete:  // complete always has a record (handled above)
            response->set_state(v1::TABLE_STATE_ABSENT);
            break;
        }
        return Status::OK;
    });
}

Status CacheServiceImpl::StreamTable(grpc::ServerContext* context,
                                     const v1::StreamTableRequest* request,
                                     grpc::ServerWriter<v1::TableBand>* writer) {
    return guarded("StreamTable", [&]() -> Status {
        if (Status s = check_token(*context, m_limits.token); !s.ok())
            return s;
        const auto start = std::chrono::steady_clock::now();
        const auto key = key_from_bytes(request->table_key(), "StreamTable: table_key");
        if (!key)
            return to_status(key.error());
        const bool inspect = request->inspect();
        const auto payload =
            m_core.open_table(*key, inspect ? store::ReadMode::inspect : store::ReadMode::serve);
        if (!payload)
            return to_status(payload.error());
        if (!*payload)
            return Status(StatusCode::NOT_FOUND,
                          "StreamTable: no complete table " + store::key_to_hex(*key));
        const std::vector<std::uint8_t>& bytes = ***payload;
        const std::uint32_t bands = band_count(bytes.size());
        if (request->first_band() >= bands)
            return Status(StatusCode::OUT_OF_RANGE,
                          fmt::format("StreamTable: first_band {} but the table has {} bands",
                                      request->first_band(), bands));
        std::uint64_t sent = 0;
        std::uint32_t band = request->first_band();
        v1::TableBand msg;
        msg.set_table_key(key_bytes(*key));
        msg.set_table_format_version(table::k_table_format_version);
        msg.set_band_count(bands);
        msg.set_total_bytes(bytes.size());
        for (; band < bands; ++band) {
            if (context->IsCancelled())
                break;
            const std::uint64_t offset = std::uint64_t{band} * k_band_bytes;
            const std::uint64_t size = std::min<std::uint64_t>(k_band_bytes, bytes.size() - offset);
            msg.set_band_index(band);
            msg.set_offset(offset);
            msg.set_data(reinterpret_cast<const char*>(bytes.data() + offset), size);
            if (!writer->Write(msg))
                break;
            sent += size;
        }
        const bool whole = band == bands;
        if (!inspect)  // an inspection read (export) is no use of the table
            m_core.count_served(sent, whole);
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                .count();
        log::info(fmt::format("table {} {} ({} bands from {}, {} bytes, {:.1f} ms{})",
                              table::short_key(*key), inspect ? "read for inspection" : "served",
                              band - request->first_band(), request->first_band(), sent, ms,
                              whole ? "" : ", cut short"));
        if (!whole)
            return Status(StatusCode::CANCELLED, "StreamTable: client went away");
        return Status::OK;
    });
}

Status CacheServiceImpl::ListTables(grpc::ServerContext* context,
                                    const v1::ListTablesRequest* request,
                                    v1::ListTablesResponse* response) {
    return guarded("ListTables", [&]() -> Status {
        if (Status s = check_token(*context, m_limits.token); !s.ok())
            return s;
        std::optional<scene::MeshHash> mesh;
        if (!request->mesh_hash().empty()) {
            auto h = mesh_hash_from_bytes(request->mesh_hash(), "ListTables: mesh_hash");
            if (!h)
                return to_status(h.error());
            mesh = *h;
        }
        const auto rows = m_core.list_tables(mesh, request->limit());
        if (!rows)
            return to_status(rows.error());
        for (const store::TableRecord& r : *rows)
            record_to_info(r, response->add_tables());
        return Status::OK;
    });
}

Status CacheServiceImpl::InspectTable(grpc::ServerContext* context,
                                      const v1::InspectTableRequest* request,
                                      v1::InspectTableResponse* response) {
    return guarded("InspectTable", [&]() -> Status {
        if (Status s = check_token(*context, m_limits.token); !s.ok())
            return s;
        const auto key = key_from_bytes(request->table_key(), "InspectTable: table_key");
        if (!key)
            return to_status(key.error());
        const auto found = m_core.inspect(*key);
        if (!found)
            return to_status(found.error());
        if (!*found)
            return Status(StatusCode::NOT_FOUND,
                          "InspectTable: no stored table " + store::key_to_hex(*key));
        const Inspection& in = **found;
        record_to_info(in.record, response->mutable_info());
        for (std::uint32_t o : in.summary.object_ids)
            response->add_object_ids(o);
        for (std::uint32_t n : in.summary.triangle_counts)
            response->add_triangle_counts(n);
        for (std::uint64_t n : in.summary.entries_per_row)
            response->add_entries_per_row(n);
        response->set_max_entries_per_cell(in.summary.max_entries_per_cell);
        response->set_nonempty_cells(in.summary.nonempty_cells);
        response->set_unbounded_entries(in.summary.unbounded_entries);
        response->set_max_bound(in.summary.max_bound);
        response->set_spec_json(in.spec_json);
        return Status::OK;
    });
}

}  // namespace caustics::service
