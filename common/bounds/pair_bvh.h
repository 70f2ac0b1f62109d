// SPDX-License-Identifier: Apache-2.0
// A bounding-volume hierarchy over axis-aligned boxes (the vertex-2 triangles of the pair
// pruning, pair_candidates.cpp): median split at the middle of the longest centroid axis
// (half / half when that leaves a side empty), leaves of at most k_leaf_size items.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "common/geometry/vec.h"

namespace caustics::bounds::pair_detail {

struct BvhNode {
    Vec3 lo{0.0}, hi{0.0};
    std::uint32_t first = 0;  // leaf: first index into Bvh::items; inner: left child
    std::uint32_t count = 0;  // leaf: item count; inner: 0 (right child = left + 1)
};

struct Bvh {
    static constexpr std::uint32_t k_leaf_size = 4;
    std::vector<BvhNode> nodes;        // nodes[0] is the root (empty tree: no nodes)
    std::vector<std::uint32_t> items;  // item ids, grouped by leaf
};

// Builds the hierarchy over items `ids` with boxes lo[id], hi[id].
Bvh build_bvh(std::span<const std::uint32_t> ids, std::span<const Vec3> lo,
              std::span<const Vec3> hi);

}  // namespace caustics::bounds::pair_detail
