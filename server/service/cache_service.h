// SPDX-License-Identifier: Apache-2.0
// CacheServiceImpl: the caustics.v1.CacheService handlers. Each converts the request to
// domain types, calls CacheCore and converts the answer back; no math, never throws
// (service::guarded), status codes as cache_service.proto documents.
#pragma once

#include <cstdint>
#include <string>

#include "caustics/v1/cache_service.grpc.pb.h"
#include "server/service/cache_core.h"

namespace caustics::service {

struct ServiceLimits {
    std::uint64_t max_mesh_bytes = std::uint64_t{256} << 20;  // canonical bytes per mesh
    std::string token;  // shared secret; empty = no authentication
};

class CacheServiceImpl final : public v1::CacheService::Service {
  public:
    // Serves `core` (which must outlive the service) under `limits`.
    CacheServiceImpl(CacheCore& core, ServiceLimits limits);

    // The RPCs; each one's contract (fields, status codes) is in cache_service.proto.

    grpc::Status UploadMesh(grpc::ServerContext* context,
                            grpc::ServerReader<v1::UploadMeshRequest>* reader,
                            v1::UploadMeshResponse* response) override;
    grpc::Status HasMeshes(grpc::ServerContext* context, const v1::HasMeshesRequest* request,
                           v1::HasMeshesResponse* response) override;
    grpc::Status RequestPrecompute(grpc::ServerContext* context,
                                   const v1::RequestPrecomputeRequest* request,
                                   v1::RequestPrecomputeResponse* response) override;
    grpc::Status WatchJob(grpc::ServerContext* context, const v1::WatchJobRequest* request,
                          grpc::ServerWriter<v1::JobProgress>* writer) override;
    grpc::Status GetTableInfo(grpc::ServerContext* context,
                              const v1::GetTableInfoRequest* request,
                              v1::TableInfo* response) override;
    grpc::Status StreamTable(grpc::ServerContext* context,
                             const v1::StreamTableRequest* request,
                             grpc::ServerWriter<v1::TableBand>* writer) override;
    grpc::Status ListTables(grpc::ServerContext* context, const v1::ListTablesRequest* request,
                            v1::ListTablesResponse* response) override;
    grpc::Status ListMeshes(grpc::ServerContext* context, const v1::ListMeshesRequest* request,
                            v1::ListMeshesResponse* response) override;
    grpc::Status InspectTable(grpc::ServerContext* context,
                              const v1::InspectTableRequest* request,
                              v1::InspectTableResponse* response) override;
    grpc::Status GetStats(grpc::ServerContext* context, const v1::GetStatsRequest* request,
                          v1::GetStatsResponse* response) override;
    grpc::Status VerifyTable(grpc::ServerContext* context,
                             const v1::VerifyTableRequest* request,
                             v1::VerifyTableResponse* response) override;
    grpc::Status EvictTables(grpc::ServerContext* context,
                             const v1::EvictTablesRequest* request,
                             v1::EvictTablesResponse* response) override;

  private:
    // Sends the stored state of `key` as one final JobProgress (no job in memory).
    grpc::Status report_stored_state(const table::TableKey& key,
                                     grpc::ServerWriter<v1::JobProgress>* writer);

    CacheCore& m_core;
    ServiceLimits m_limits;
};

}  // namespace caustics::service
