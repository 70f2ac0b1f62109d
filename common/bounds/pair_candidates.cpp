// SPDX-License-Identifier: Apache-2.0
// Candidate pairs of a two-bounce chain with staged sound pruning (pair_candidates.h).
#include "common/bounds/pair_candidates.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <limits>
#include <utility>

#include <glm/geometric.hpp>

#include "common/bounds/pair_bvh.h"
#include "common/bounds/pair_geometry.h"
#include "common/bounds/pair_piece_tests.h"
#include "common/geometry/triangle.h"
#include "common/util/check.h"
#include "common/util/parallel.h"

namespace caustics::bounds {

PairStageCounts& PairStageCounts::operator+=(const PairStageCounts& o) {
    all += o.all;
    distinct += o.distinct;
    facing += o.facing;
    direction += o.direction;
    sides += o.sides;
    half_vector += o.half_vector;
    domain += o.domain;
    return *this;
}

std::string describe(const PairStageCounts& c) {
    return "all " + std::to_string(c.all) + ", distinct " + std::to_string(c.distinct) +
           ", facing " + std::to_string(c.facing) + ", direction " +
           std::to_string(c.direction) + ", sides " + std::to_string(c.sides) +
           ", half_vector " + std::to_string(c.half_vector) + ", domain " +
           std::to_string(c.domain);
}

namespace {

using namespace pair_detail;

// The bit pattern of p0, e1, e2: equal keys = the same triangle (a self pair).
using TriangleKey = std::array<std::uint64_t, 9>;
TriangleKey key_of(const SpecularTriangle& t) {
    TriangleKey k{};
    const Vec3* v[3] = {&t.p0, &t.e1, &t.e2};
    for (int i = 0; i < 3; ++i)
        for (int c = 0; c < 3; ++c)
            k[3 * i + c] = std::bit_cast<std::uint64_t>((*v[i])[c]);
    return k;
}

bool finite(const Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Zero area (no flux) or a non-finite corner or normal: skipped.
bool degenerate(const SpecularTriangle& t) {
    return !finite(t.p0) || !finite(t.n0) || !finite(t.dn1) || !finite(t.dn2) ||
           geometry::Triangle{t.p0, t.e1, t.e2}.is_degenerate();
}

double max_abs(const Vec3& v) {
    return std::max({std::fabs(v.x), std::fabs(v.y), std::fabs(v.z)});
}

}  // namespace

std::vector<TrianglePair> candidate_pairs(scene::Chain chain,
                                          std::span<const SpecularTriangle> first_side,
                                          std::span<const double> first_ior,
                                          std::span<const SpecularTriangle> second_side,
                                          std::span<const double> second_ior, const Vec3& light,
                                          const geometry::Receiver& receiver,
                                          PairStageCounts* counts) {
    return candidate_pairs(chain, first_side, first_ior, second_side, second_ior, light,
                           receiver, PairOptions{}, counts);
}

std::vector<TrianglePair> candidate_pairs(scene::Chain chain,
                                          std::span<const SpecularTriangle> first_side,
                                          std::span<const double> first_ior,
                                          std::span<const SpecularTriangle> second_side,
                                          std::span<const double> second_ior, const Vec3& light,
                                          const geometry::Receiver& receiver,
                                          const PairOptions& options, PairStageCounts* counts) {
    PairStageCounts total;
    if (counts)
        *counts = total;
    const bool two_bounce = chain == scene::Chain::RR || chain == scene::Chain::RT ||
                            chain == scene::Chain::TR || chain == scene::Chain::TT;
    if (!two_bounce)
        return {};
    Setup s;
    s.rule1.reflect = chain == scene::Chain::RR || chain == scene::Chain::RT;
    s.rule2.reflect = chain == scene::Chain::RR || chain == scene::Chain::TR;
    CAUSTICS_CHECK(s.rule1.reflect || first_ior.size() == first_side.size());
    CAUSTICS_CHECK(s.rule2.reflect || second_ior.size() == second_side.size());
    s.light = light;
    s.receiver = receiver;
    s.receiver_corners =
        receiver_piece(receiver.origin, receiver.edge_u, receiver.edge_v, 0.0, 0.0, 1.0, 1.0);
    s.receiver_depth = std::clamp(options.receiver_depth, 0, 6);
    s.domain_depth = std::clamp(options.domain_depth, 0, 4);
    s.second_domain_depth = std::clamp(options.second_domain_depth, 0, 3);
    const int direction_depth = std::clamp(options.direction_depth, 0, 3);
    s.scale = max_abs(light);
    for (const Vec3& r : s.receiver_corners)
        s.scale = std::max(s.scale, max_abs(r));
    for (auto list : {first_side, second_side})
        for (const SpecularTriangle& t : list)
            s.scale =
                std::max({s.scale, max_abs(t.p0), max_abs(t.p0 + t.e1), max_abs(t.p0 + t.e2)});
    const int threads = options.threads > 0 ? options.threads : default_thread_count();
    const std::size_t n1 = first_side.size(), n2 = second_side.size();

    // Vertex 2, per triangle: corners, receiver side range, cones, `facing` flag.
    std::vector<Second> second(n2);
    std::vector<Vec3> second_lo(n2), second_hi(n2);
    std::vector<std::uint8_t> second_ok(n2, 0);
    parallel_for(n2, threads, [&](std::size_t j, int) {
        Second& t2 = second[j];
        t2.corners = corners_of(second_side[j]);
        second_lo[j] = t2.corners.lo;
        second_hi[j] = t2.corners.hi;
        t2.receiver_side = facing_range(t2.corners, s.receiver_corners);
        t2.normal = cone_of(t2.corners.n, 1.0);
        bool receiver_ok = !s.rule2.reflect || t2.receiver_side.hi > 0.0;
        if (!options.receiver_two_sided) {
            // Arriving from the front: N . d2 < 0 with d2 ~ x3 - x2 and N . (x3 - o) = 0,
            // i.e. N . (x2 - o) > 0 for some x2 (linear: a corner of the enlarged t2).
            const Vec3 rn = receiver.scaled_normal();
            double front = -std::numeric_limits<double>::infinity(), size = 0.0;
            for (const Vec3& p : t2.corners.p) {
                front = std::max(front, glm::dot(rn, p - receiver.origin));
                size = std::max({size, max_abs(p), max_abs(receiver.origin)});
            }
            receiver_ok = receiver_ok && front > -1e-12 * max_abs(rn) * size;
        }
        second_ok[j] = !degenerate(second_side[j]) && receiver_ok;
        if (second_ok[j])
            receiver_cones(s, t2.corners, 0.0, 0.0, 1.0, s.receiver_depth, t2.receiver);
    });
    std::vector<std::uint32_t> usable;
    for (std::size_t j = 0; j < n2; ++j)
        if (second_ok[j])
            usable.push_back(static_cast<std::uint32_t>(j));
    const Bvh bvh = build_bvh(usable, second_lo, second_hi);

    // Self pairs: second-side triangles sorted by key.
    std::vector<std::pair<TriangleKey, std::uint32_t>> keys(n2);
    for (std::size_t j = 0; j < n2; ++j)
        keys[j] = {key_of(second_side[j]), static_cast<std::uint32_t>(j)};
    std::sort(keys.begin(), keys.end());

    constexpr std::size_t k_block = 16;
    const std::size_t blocks = (n1 + k_block - 1) / k_block;
    std::vector<std::vector<TrianglePair>> block_pairs(blocks);
    std::vector<PairStageCounts> block_counts(blocks);
    std::atomic<std::size_t> done{0};
    parallel_for(blocks, threads, [&](std::size_t b, int) {
        // Local results, stored once at the end (no false sharing between workers).
        PairStageCounts c;
        std::vector<TrianglePair> found;
        std::vector<std::pair<std::uint32_t, std::uint64_t>> stack;
        std::vector<Corners> pieces;
        std::vector<DirectionBox> dirs;
        const std::size_t end = std::min(n1, (b + 1) * k_block);
        for (std::size_t i = b * k_block; i < end; ++i) {
            const SpecularTriangle& tri = first_side[i];
            const TriangleKey key = key_of(tri);
            const auto self = std::equal_range(
                keys.begin(), keys.end(), std::pair<TriangleKey, std::uint32_t>{key, 0},
                [](const auto& x, const auto& y) { return x.first < y.first; });
            std::uint64_t self_ok = 0;
            for (auto it = self.first; it != self.second; ++it)
                self_ok += second_ok[it->second];
            c.all += n2;
            c.distinct += n2 - static_cast<std::uint64_t>(self.second - self.first);
            const Corners c1 = corners_of(tri);
            VertexRule rule1 = s.rule1;
            if (!rule1.reflect)
                rule1.ior = first_ior[i];
            const std::array<Vec3, 1> light_point{s.light};
            const Range light_side = facing_range(c1, light_point);
            // Direction pieces: 4^depth sub-triangles of t1 with their d1 boxes.
            pieces.assign(1, c1);
            for (int d = 0; d < direction_depth; ++d) {
                std::vector<Corners> next;
                for (const Corners& p : pieces)
                    for (const Corners& q : split(p))
                        next.push_back(q);
                pieces.swap(next);
            }
            dirs.clear();
            std::uint64_t mask = 0;
            for (std::size_t k = 0; k < pieces.size(); ++k) {
                dirs.push_back(outgoing_box(pieces[k], s.light, rule1));
                if (!dirs.back().empty)
                    mask |= std::uint64_t{1} << k;
            }
            const bool ok =
                !degenerate(tri) && mask != 0 && (!rule1.reflect || light_side.hi > 0.0);
            if (!ok)
                continue;
            c.facing += usable.size() - self_ok;
            if (bvh.nodes.empty())
                continue;
            Setup si = s;
            si.rule1 = rule1;
            stack.assign(1, {0u, mask});
            while (!stack.empty()) {
                const auto [index, alive] = stack.back();
                stack.pop_back();
                const BvhNode& node = bvh.nodes[index];
                std::uint64_t m = 0;
                for (std::size_t k = 0; k < pieces.size(); ++k)
                    if ((alive >> k & 1) &&
                        ray_may_meet(pieces[k].lo, pieces[k].hi, dirs[k], node.lo, node.hi))
                        m |= std::uint64_t{1} << k;
                if (m == 0)
                    continue;
                if (node.count == 0) {
                    stack.push_back({node.first, m});
                    stack.push_back({node.first + 1, m});
                    continue;
                }
                for (std::uint32_t q = node.first; q < node.first + node.count; ++q) {
                    const std::uint32_t j = bvh.items[q];
                    if (key_of(second_side[j]) == key)
                        continue;  // self pair (not counted after `distinct`)
                    bool hit = false;
                    for (std::size_t k = 0; k < pieces.size() && !hit; ++k)
                        hit = (m >> k & 1) && ray_may_meet(pieces[k].lo, pieces[k].hi, dirs[k],
                                                           second_lo[j], second_hi[j]);
                    if (!hit)
                        continue;
                    ++c.direction;
                    const Second& t2 = second[j];
                    const Corners& c2 = t2.corners;
                    VertexRule rule2 = s.rule2;
                    if (!rule2.reflect)
                        rule2.ior = second_ior[j];
                    si.rule2 = rule2;
                    if (sides_excluded(rule1, light_side, facing_range(c1, c2.p)) ||
                        sides_excluded(rule2, facing_range(c2, c1.p), t2.receiver_side))
                        continue;
                    ++c.sides;
                    if (!piece_possible(si, c1, t2))
                        continue;
                    ++c.half_vector;
                    if (!domain_possible(si, c1, t2, si.domain_depth))
                        continue;
                    ++c.domain;
                    found.push_back({static_cast<std::uint32_t>(i), j});
                }
            }
        }
        std::sort(found.begin(), found.end());
        block_pairs[b] = std::move(found);
        block_counts[b] = c;
        const std::size_t finished = done.fetch_add(end - b * k_block) + (end - b * k_block);
        if (options.on_progress)
            options.on_progress(finished, n1);
    });

    std::size_t size = 0;
    for (std::size_t b = 0; b < blocks; ++b) {
        total += block_counts[b];
        size += block_pairs[b].size();
    }
    std::vector<TrianglePair> pairs;
    pairs.reserve(size);
    for (auto& block : block_pairs)
        pairs.insert(pairs.end(), block.begin(), block.end());
    if (counts)
        *counts = total;
    return pairs;
}

}  // namespace caustics::bounds
