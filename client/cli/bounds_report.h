// SPDX-License-Identifier: Apache-2.0
// Text reports of caustics-bounds: --stats and --debug-key.
#pragma once

#include <string>

#include "common/bounds/table_compute.h"
#include "common/scene/scene.h"

namespace caustics::cli {

// Returns, per table the scene calls for, the key in hex and the hashed text.
std::string describe_keys(const scene::Scene& scene);

// Returns per-table statistics: triangles, nodes, leaves, depth, certified sub-domains,
// unbounded leaves, entries, bytes and timings (ms per triangle, us per node); for
// two-bounce tables the candidate pairs left after each pruning stage
// (bounds::PairStageCounts), the pairs' quadtree counts (bounds::PairStats) and ms per
// pair.
std::string describe_reports(const bounds::ComputeResult& result);

}  // namespace caustics::cli
