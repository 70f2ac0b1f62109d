// SPDX-License-Identifier: Apache-2.0
// Helpers shared by the light tracer and renderer tests: scenes from JSON text (and the
// flat-mirror scene both use), per-cell estimator sums, Gauss-Legendre cell means of
// closed forms, and the z-test that compares them (Bonferroni per cell and channel, plus
// a chi-square over cells).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "client/render/bsdf.h"
#include "client/render/light_tracer.h"
#include "common/geometry/receiver.h"
#include "common/scene/scene.h"
#include "tests/support/test_scene.h"

namespace caustics::render::testing_scenes {

// Returns the scene parsed from `json` with meshes relative to `base_dir` (fails the
// test on a parse error).
inline scene::Scene load_scene_text(const std::string& json,
                                    const std::string& base_dir = CAUSTICS_TEST_MESHES) {
    return caustics::testing::parse_test_scene(json, "test.json", base_dir);
}

// Floor y = 0 (2 x 2, normal +y), a large gold mirror y = 0.6 facing down, the light
// between them and off-centre, so that incidence reaches 65 degrees (gold's blue
// reflectance there is 21% above normal incidence).
inline std::string mirror_scene(bool floor_faces_up, bool two_sided, const char* effects) {
    const char* floor_quad = floor_faces_up
                                 ? R"("origin": [-1, 0, 1], "edge_u": [2, 0, 0], "edge_v": [0, 0, -2])"
                                 : R"("origin": [-1, 0, -1], "edge_u": [2, 0, 0], "edge_v": [0, 0, 2])";
    return std::string(R"({
  "format": "caustics-scene/1",
  "lights": [{"type": "point", "position": [0.9, 0.3, 0.2], "intensity": [5, 4, 3]}],
  "materials": {
    "gold": {"type": "conductor", "eta": [0.143, 0.375, 1.442], "k": [3.982, 2.385, 1.603]},
    "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"quad": {"origin": [-4, 0.6, -4], "edge_u": [8, 0, 0], "edge_v": [0, 0, 8]},
     "material": "gold"},
    {"quad": {)") + floor_quad + R"(}, "material": "floor", "receiver": true,
     "two_sided": )" + (two_sided ? "true" : "false") + R"(}
  ],
  "caustics": {"effects": )" + effects + R"(, "grid_resolution": 8}
})";
}

// Sums of independent estimator terms per cell: mean = sum, Var(mean) = sum2 - sum^2 / N
// for N terms X_k whose sum is the estimate (photons: X_k = Phi_k 1(cell) / A_cell).
struct CellStats {
    explicit CellStats(int res_)
        : res(res_), sum(static_cast<std::size_t>(res_ * res_), Spectrum(0.0)),
          sum2(sum) {}
    void add(int i, int j, const Spectrum& x) {
        const auto c = static_cast<std::size_t>(j * res + i);
        sum[c] += x;
        sum2[c] += x * x;
    }
    Spectrum estimate(std::size_t c) const { return sum[c]; }
    Spectrum variance(std::size_t c) const {
        return sum2[c] - sum[c] * sum[c] / static_cast<double>(photons);
    }

    int res;
    std::vector<Spectrum> sum, sum2;
    std::uint64_t photons = 0;
};

// Returns the mean of f over cell (i, j) of `quad` (6 x 6 Gauss-Legendre nodes).
inline Spectrum gauss_cell_mean(const geometry::Receiver& quad, int res, int i, int j,
                                const std::function<Spectrum(const Vec3&)>& f) {
    static constexpr double x[6] = {-0.9324695142031521, -0.6612093864662645,
                                    -0.2386191860831909, 0.2386191860831909,
                                    0.6612093864662645,  0.9324695142031521};
    static constexpr double w[6] = {0.1713244923791704, 0.3607615730481386,
                                    0.4679139345726910, 0.4679139345726910,
                                    0.3607615730481386, 0.1713244923791704};
    Spectrum acc(0.0);
    for (int a = 0; a < 6; ++a)
        for (int b = 0; b < 6; ++b) {
            const double u = (i + 0.5 + 0.5 * x[a]) / res, v = (j + 0.5 + 0.5 * x[b]) / res;
            acc += (0.25 * w[a] * w[b]) * f(quad.point(u, v));
        }
    return acc;
}

// Compares estimates with variances against expected values, per cell and channel:
// |z| < 4.5 each (Bonferroni: with up to 1000 tests the family-wise false alarm rate is
// below 0.7%), and per channel sum z^2 below the chi-square(cells) mean + 6 sd (p below
// about 1e-5 in the normal approximation). An estimate with zero variance must equal
// the expected value within 1e-12 relative.
inline void expect_z_match(const std::vector<Spectrum>& estimate,
                           const std::vector<Spectrum>& variance,
                           const std::vector<Spectrum>& expected, const std::string& what) {
    ASSERT_EQ(estimate.size(), expected.size());
    for (int ch = 0; ch < 3; ++ch) {
        double chi2 = 0.0;
        int dof = 0;
        for (std::size_t c = 0; c < estimate.size(); ++c) {
            const double e = estimate[c][ch], x = expected[c][ch], v = variance[c][ch];
            if (!(v > 0.0)) {
                EXPECT_NEAR(e, x, 1e-12 * std::abs(x) + 1e-300)
                    << what << ": cell " << c << " channel " << ch << " has no variance";
                continue;
            }
            const double z = (e - x) / std::sqrt(v);
            chi2 += z * z;
            ++dof;
            EXPECT_LT(std::abs(z), 4.5) << what << ": cell " << c << " channel " << ch
                                        << ": " << e << " vs " << x << " (z " << z << ")";
        }
        EXPECT_LT(chi2, dof + 6.0 * std::sqrt(2.0 * dof)) << what << ": channel " << ch;
    }
}

// expect_z_match of the photon sums in `cells` against the cell means of f over `quad`.
inline void expect_cells_match(const CellStats& cells, const geometry::Receiver& quad,
                               const std::function<Spectrum(const Vec3&)>& f) {
    std::vector<Spectrum> est, var, expected;
    for (int j = 0; j < cells.res; ++j)
        for (int i = 0; i < cells.res; ++i) {
            const auto c = static_cast<std::size_t>(j * cells.res + i);
            est.push_back(cells.estimate(c));
            var.push_back(cells.variance(c));
            expected.push_back(gauss_cell_mean(quad, cells.res, i, j, f));
            // Every cell of these scenes is lit: a cell without photons is a failure.
            EXPECT_GT(cells.estimate(c)[0], 0.0) << "cell (" << i << ", " << j << ")";
        }
    expect_z_match(est, var, expected, "photon cell means");
}

// Traces `photons` photons of light 0 in batches of 4096 (SampleRng streams = batch) and
// accumulates per-cell sums of the estimator terms X_k = Phi_k / A_cell of receiver 0.
inline CellStats trace_cells(const LightTracer& lt, const scene::Scene& sc,
                             std::uint64_t photons, std::uint64_t seed) {
    const scene::SceneReceiver& rec = sc.receivers[0];
    const int res = sc.caustics.grid_resolution;
    CellStats stats(res);
    const double cell_area = rec.quad.area() / (res * res);
    LightTraceStats counters;
    constexpr std::uint64_t k_batch = 4096;
    for (std::uint64_t b = 0; b * k_batch < photons; ++b) {
        SampleRng rng(seed, b, 0);
        for (std::uint64_t k = b * k_batch; k < std::min(photons, (b + 1) * k_batch); ++k) {
            const auto hit = lt.trace_photon(0, photons, rng, &counters);
            if (!hit)
                continue;
            EXPECT_EQ(hit->receiver, 0u);
            const geometry::CellIndex c = rec.quad.cell_of_point(hit->point, res);
            stats.add(c.i, c.j, hit->flux / cell_area);
        }
    }
    EXPECT_EQ(counters.emitted, photons);
    stats.photons = photons;
    return stats;
}

}  // namespace caustics::render::testing_scenes
