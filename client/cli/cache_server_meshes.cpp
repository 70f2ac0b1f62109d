// SPDX-License-Identifier: Apache-2.0
#include "client/cli/cache_server_meshes.h"

#include <map>

namespace caustics::cli {

TableRow table_row_of(const net::RemoteTableRecord& r) {
    TableRow t;
    t.key = r.key;
    t.mesh_hashes = r.mesh_hashes;
    t.chain = r.chain;
    t.light = r.light;
    t.receiver = r.receiver;
    t.res = r.res;
    t.params = r.parameters;
    t.producer = r.producer;
    t.format_version = r.format_version;
    t.entries = r.entries;
    t.payload_bytes = r.serialized_bytes;
    t.checksum = r.checksum;
    t.created_at = r.created_unix_ms / 1000;  // the server sends unix seconds * 1000
    t.last_access = r.last_access_unix_ms / 1000;
    t.compute_seconds = r.compute_ms / 1000.0;
    return t;
}

MeshRow mesh_row_of(const net::RemoteMeshRecord& m) {
    return MeshRow{m.hash, m.triangles, m.bytes, m.created_unix_ms / 1000};
}

EvictReport evict_report_of(const net::RemoteEvictResult& evicted,
                                   const std::vector<TableRow>& before) {
    std::map<table::TableKey, const TableRow*> by_key;
    for (const auto& t : before)
        by_key[t.key] = &t;
    EvictReport report;
    report.bytes = evicted.bytes_freed;
    for (const auto& key : evicted.evicted) {
        const auto it = by_key.find(key);
        if (it != by_key.end()) {
            report.tables.push_back(*it->second);
        } else {
            TableRow row;
            row.key = key;
            report.tables.push_back(std::move(row));
        }
    }
    for (const auto& m : evicted.meshes)
        report.meshes.push_back(mesh_row_of(m));
    return report;
}

} // namespace caustics::cli
