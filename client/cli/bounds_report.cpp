// SPDX-License-Identifier: Apache-2.0
#include "client/cli/bounds_report.h"

#include <algorithm>
#include <cstdio>

namespace caustics::cli {
namespace {

std::string hex(const table::TableKey& key) {
    static const char* digits = "0123456789abcdef";
    std::string out;
    for (auto b : key) {
        out += digits[b >> 4];
        out += digits[b & 15];
    }
    return out;
}

std::string spec_name(const bounds::TableSpec& spec) {
    return std::string(scene::chain_name(spec.chain)) + " light " +
           std::to_string(spec.light) + " receiver " + std::to_string(spec.receiver);
}

}  // namespace

std::string describe_keys(const scene::Scene& scene) {
    const bounds::BoundParams params = bounds::bound_params_of(scene);
    std::string out;
    const std::vector<scene::Chain> planned = bounds::table_chains(scene, nullptr);
    for (scene::Chain chain : scene.effects.chains) {
        // Two-bounce tables are planned (and keyed) only with objects for both vertices.
        if (table::is_two_bounce(chain) &&
            std::find(planned.begin(), planned.end(), chain) == planned.end())
            continue;
        for (std::size_t l = 0; l < scene.lights.size(); ++l)
            for (std::size_t r = 0; r < scene.receivers.size(); ++r) {
                const bounds::TableSpec spec{chain, static_cast<int>(l), static_cast<int>(r)};
                out += "key " + spec_name(spec) + ": " +
                       hex(bounds::table_key(scene, spec, params)) + "\n";
                out += bounds::describe_table_key(scene, spec, params);
            }
    }
    return out;
}

std::string describe_reports(const bounds::ComputeResult& result) {
    std::string out;
    char line[512];
    for (std::size_t k = 0; k < result.tables.size(); ++k) {
        const auto& t = result.tables[k];
        const auto& r = result.reports[k];
        const auto& s = r.stats;
        const double tris = static_cast<double>(std::max<std::size_t>(r.triangles, 1));
        const double nodes = static_cast<double>(std::max<long>(s.nodes, 1));
        std::snprintf(line, sizeof line,
                      "table %s (key %s)\n"
                      "  triangles %zu, nodes %ld (%.1f per triangle), leaves %ld, "
                      "discarded %ld, max depth %d\n"
                      "  certified sub-domains %ld, unbounded leaves %ld, whole-receiver "
                      "leaves %ld, node-cap hits %ld\n"
                      "  entries %zu, max per cell %zu, table bytes %zu\n"
                      "  wall %.3f s; bounding CPU %.3f s = %.3f ms per triangle, %.2f us "
                      "per node\n",
                      spec_name(r.spec).c_str(), hex(t.header().key).c_str(), r.triangles,
                      s.nodes, static_cast<double>(s.nodes) / tris, s.leaves, s.discarded,
                      s.max_depth, s.certified_groups, s.unbounded_leaves,
                      s.unresolved_leaves, s.node_cap_hits, t.entry_count(),
                      t.max_entries_per_cell(), t.bytes(), r.seconds, r.triangle_seconds,
                      1e3 * r.triangle_seconds / tris, 1e6 * r.triangle_seconds / nodes);
        out += line;
    }
    return out;
}

}  // namespace caustics::cli
