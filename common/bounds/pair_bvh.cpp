// SPDX-License-Identifier: Apache-2.0
// BVH construction for the pair pruning (pair_bvh.h).
#include "common/bounds/pair_bvh.h"

#include <algorithm>

#include <glm/common.hpp>

namespace caustics::bounds::pair_detail {
namespace {

struct Builder {
    std::span<const Vec3> lo, hi;
    Bvh bvh;

    Vec3 centre(std::uint32_t id) const { return 0.5 * (lo[id] + hi[id]); }

    // Builds the node `index` over items [begin, end) of bvh.items.
    void build(std::uint32_t index, std::uint32_t begin, std::uint32_t end) {
        BvhNode node;
        node.lo = lo[bvh.items[begin]];
        node.hi = hi[bvh.items[begin]];
        Vec3 c_lo = centre(bvh.items[begin]), c_hi = c_lo;
        for (std::uint32_t k = begin; k < end; ++k) {
            const std::uint32_t id = bvh.items[k];
            node.lo = glm::min(node.lo, lo[id]);
            node.hi = glm::max(node.hi, hi[id]);
            c_lo = glm::min(c_lo, centre(id));
            c_hi = glm::max(c_hi, centre(id));
        }
        if (end - begin <= Bvh::k_leaf_size) {
            node.first = begin;
            node.count = end - begin;
            bvh.nodes[index] = node;
            return;
        }
        const Vec3 extent = c_hi - c_lo;
        const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0
                         : extent.y >= extent.z                       ? 1
                                                                      : 2;
        const double cut = 0.5 * (c_lo[axis] + c_hi[axis]);
        auto* first = bvh.items.data() + begin;
        auto* last = bvh.items.data() + end;
        auto* middle = std::partition(first, last,
                                      [&](std::uint32_t id) { return centre(id)[axis] < cut; });
        if (middle == first || middle == last) {
            middle = first + (end - begin) / 2;
            std::nth_element(first, middle, last, [&](std::uint32_t a, std::uint32_t b) {
                return centre(a)[axis] < centre(b)[axis];
            });
        }
        const auto split = static_cast<std::uint32_t>(middle - bvh.items.data());
        const auto left = static_cast<std::uint32_t>(bvh.nodes.size());
        bvh.nodes.emplace_back();
        bvh.nodes.emplace_back();
        node.first = left;
        node.count = 0;
        bvh.nodes[index] = node;
        build(left, begin, split);
        build(left + 1, split, end);
    }
};

}  // namespace

Bvh build_bvh(std::span<const std::uint32_t> ids, std::span<const Vec3> lo,
              std::span<const Vec3> hi) {
    Builder b{lo, hi, {}};
    if (ids.empty())
        return b.bvh;
    b.bvh.items.assign(ids.begin(), ids.end());
    b.bvh.nodes.reserve(2 * ids.size() / Bvh::k_leaf_size + 2);
    b.bvh.nodes.emplace_back();
    b.build(0, 0, static_cast<std::uint32_t>(ids.size()));
    return b.bvh;
}

}  // namespace caustics::bounds::pair_detail
