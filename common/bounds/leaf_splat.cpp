// SPDX-License-Identifier: Apache-2.0
#include "common/bounds/leaf_splat.h"

#include <algorithm>
#include <cmath>

#include "common/bounds/bound_params.h"

namespace caustics::bounds {

bool cell_span(const math::Interval& r, int res, int* first, int* last) {
    if (!(r.upper() >= 0.0) || !(r.lower() <= 1.0))
        return false;
    const double lo = math::next_down(std::max(0.0, r.lower()) * res);
    const double hi = math::next_up(std::min(1.0, r.upper()) * res);
    *first = std::clamp(static_cast<int>(std::floor(lo)), 0, res - 1);
    *last = std::clamp(static_cast<int>(std::floor(hi)), 0, res - 1);
    return true;
}

namespace {

// Per-thread dense scratch grids: per-group max and per-cell sum, with touched lists.
struct SplatScratch {
    std::vector<double> group_max, sum;
    std::vector<std::int32_t> group_cells, sum_cells;
};

}  // namespace

std::vector<CellBound> splat_leaves(std::vector<SplatLeaf>& leaves, int res) {
    thread_local SplatScratch s;
    const std::size_t cells = static_cast<std::size_t>(res) * static_cast<std::size_t>(res);
    if (s.sum.size() != cells) {
        s.group_max.assign(cells, -1.0);
        s.sum.assign(cells, -1.0);
    }
    std::sort(leaves.begin(), leaves.end(),
              [](const SplatLeaf& a, const SplatLeaf& b) { return a.group < b.group; });
    s.sum_cells.clear();
    for (std::size_t first = 0; first < leaves.size();) {
        std::size_t last = first;
        s.group_cells.clear();
        for (; last < leaves.size() && leaves[last].group == leaves[first].group; ++last) {
            const SplatLeaf& l = leaves[last];
            for (int j = l.j0; j <= l.j1; ++j)
                for (int i = l.i0; i <= l.i1; ++i) {
                    const auto c = static_cast<std::int32_t>(j * res + i);
                    double& m = s.group_max[static_cast<std::size_t>(c)];
                    if (m < 0.0)
                        s.group_cells.push_back(c);
                    m = std::max(m, l.value);
                }
        }
        for (std::int32_t c : s.group_cells) {  // one path per point per group: add max
            double& m = s.group_max[static_cast<std::size_t>(c)];
            double& total = s.sum[static_cast<std::size_t>(c)];
            if (total < 0.0) {
                s.sum_cells.push_back(c);
                total = 0.0;
            }
            total = std::min(k_unbounded, math::next_up(total + m));
            m = -1.0;
        }
        first = last;
    }
    std::vector<CellBound> out;
    out.reserve(s.sum_cells.size());
    for (std::int32_t c : s.sum_cells) {
        double& total = s.sum[static_cast<std::size_t>(c)];
        out.push_back(CellBound{c % res, c / res, total});
        total = -1.0;
    }
    return out;
}

}  // namespace caustics::bounds
