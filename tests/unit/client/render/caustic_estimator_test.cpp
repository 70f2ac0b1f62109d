// SPDX-License-Identifier: Apache-2.0
// Unbiasedness of the bounded caustic estimator: on a wavy gold sheet (R) and a wavy
// glass surface (T) with several entries per cell and many P_T < 1, the mean of bounded
// estimates over seeds equals the enumerate value, at fixed points and averaged over
// random points of a cell.
//
// Sigma rule. Each estimate is D = bounded - enumerate, a sum over bins of bounded
// Horvitz-Thompson terms: a tuple with P_T < 1 contributes f_T / P_T <= I B_T / (gamma
// B_T) = I / gamma (f_T <= I B_T since F <= 1, V <= 1 and the bound is conservative,
// which the test also checks). With N = 1000 (600 per cell) i.i.d. draws the mean is
// close to normal, and the estimated standard error is within a few % of the true one.
// We require |mean(D)| <= 5 se per point: a false failure has probability ~6e-7 per
// point, below 1e-5 for the ~30 points of this file together (Bonferroni). When every
// draw is identical (se = 0), D must be 0 up to rounding.
#include "client/render/caustic_estimator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "tests/support/procedural_meshes.h"
#include "tests/unit/client/render/render_fixtures.h"

namespace caustics::render {
namespace {

namespace ct = caustics::testing;
using testing::build_scene;

// A wavy gold sheet at y = 0 (6 x 6 quads), light above it, ceiling receiver y = 2.5.
std::string reflect_scene() {
    return R"({
  "format": "caustics-scene/1",
  "lights": [{"type": "point", "position": [0.2, 1.0, 0.1], "intensity": [10, 20, 30]}],
  "materials": {
    "gold": {"type": "conductor", "eta": [0.143, 0.375, 1.442], "k": [3.982, 2.385, 1.603]},
    "wall": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"mesh": "sheet.obj", "material": "gold"},
    {"quad": {"origin": [-4, 2.5, -4], "edge_u": [8, 0, 0], "edge_v": [0, 0, 8]},
     "material": "wall", "receiver": true}
  ],
  "caustics": {"effects": "auto", "grid_resolution": 16, "alpha": 2.0, "sigma": 1e-4,
               "min_box": 1e-2, "tolerance": 0.5}
})";
}

// A wavy glass surface at y = 1 (one interface, 4 x 4 quads), light above, floor below.
std::string refract_scene() {
    return R"({
  "format": "caustics-scene/1",
  "lights": [{"type": "point", "position": [0.2, 2.0, 0.1], "intensity": [10, 20, 30]}],
  "materials": {
    "glass": {"type": "dielectric", "ior": 1.5},
    "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"mesh": "sheet.obj", "material": "glass"},
    {"quad": {"origin": [-3, 0, 3], "edge_u": [6, 0, 0], "edge_v": [0, 0, -6]},
     "material": "floor", "receiver": true}
  ],
  "caustics": {"effects": "auto", "grid_resolution": 16, "alpha": 2.0, "sigma": 1e-4,
               "min_box": 1e-2, "tolerance": 0.5}
})";
}

struct Case {
    std::unique_ptr<testing::TestScene> ts;
    double gamma = 0.0;  // 0.5 / median finite bound: many P_T < 1
};

Case make_case(const std::string& json, const geometry::Mesh& sheet,
               const testing::TempDir& dir) {
    testing::write_obj(sheet, dir.path(), "sheet.obj");
    Case c;
    c.ts = build_scene(json, dir.path());
    if (!c.ts || c.ts->tables.size() != 1) {
        ADD_FAILURE() << "expected one table";
        c.ts.reset();
        return c;
    }
    std::vector<float> b;
    for (float v : c.ts->tables[0].bounds())
        if (v > 0.0f && v < 1e30f)
            b.push_back(v);
    std::nth_element(b.begin(), b.begin() + b.size() / 2, b.end());
    c.gamma = 0.5 / b[b.size() / 2];
    return c;
}

// Receiver points with a lit enumerate value whose cell has >= 4 entries and >= 2 of
// them with P_T < 1 under `gamma`.
std::vector<Vec3> pick_points(const Case& c, const CausticEstimator& en,
                              const table::GammaChoice& gamma, int count) {
    const scene::SceneReceiver& r = c.ts->scene.receivers[0];
    const table::Table& t = c.ts->tables[0];
    std::mt19937_64 gen(2024);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    std::vector<Vec3> out;
    for (int tries = 0; tries < 20000 && static_cast<int>(out.size()) < count; ++tries) {
        const Vec2 uv(u01(gen), u01(gen));
        const geometry::CellIndex ci = geometry::cell_of(uv, static_cast<int>(t.res()));
        const table::CellView cell = t.cell(static_cast<std::uint32_t>(ci.i),
                                            static_cast<std::uint32_t>(ci.j));
        if (cell.size() < 4)
            continue;
        const table::CellSampler s(cell, gamma);
        int below = 0;
        for (std::size_t k = 0; k < s.size(); ++k)
            below += s.probability(k) < 1.0;
        if (below < 2)
            continue;
        const Vec3 x = r.quad.point(uv);
        SampleRng rng(0, 0, 0);
        if (en.irradiance(0, x, ReceiverSide::front, rng, nullptr).x > 0.0)
            out.push_back(x);
    }
    return out;
}

struct Moments {
    double mean = 0.0, se = 0.0, scale = 0.0;
};

// Mean and standard error of d over channel c; scale = mean |reference| for rounding.
Moments moments(const std::vector<double>& d, double scale) {
    Moments m;
    m.scale = scale;
    for (double v : d)
        m.mean += v;
    m.mean /= static_cast<double>(d.size());
    double ss = 0.0;
    for (double v : d)
        ss += (v - m.mean) * (v - m.mean);
    m.se = std::sqrt(ss / static_cast<double>(d.size() - 1) / static_cast<double>(d.size()));
    return m;
}

void expect_unbiased(const Moments& m, const std::string& what) {
    if (m.se == 0.0)
        EXPECT_LE(std::fabs(m.mean), 1e-12 * m.scale) << what;
    else
        EXPECT_LE(std::fabs(m.mean), 5.0 * m.se) << what << " z=" << m.mean / m.se;
}

// Fixed points: mean over seeds of bounded - enumerate, every channel.
void check_points(const Case& c, const table::GammaChoice& gamma, const char* label) {
    IntegratorOptions eo, bo;
    eo.mode = RenderMode::enumerate;
    bo.gamma = gamma;
    const auto& ts = *c.ts;
    const CausticEstimator en(ts.scene, *ts.embree, ts.tables, eo);
    const CausticEstimator bd(ts.scene, *ts.embree, ts.tables, bo);
    const std::vector<Vec3> points = pick_points(c, en, gamma, 12);
    ASSERT_EQ(points.size(), 12u) << label;
    const Vec3 intensity = ts.scene.lights[0].intensity;
    constexpr int n = 1000;
    double max_z = 0.0, selected = 0.0, entries = 0.0;
    for (std::size_t k = 0; k < points.size(); ++k) {
        SampleRng r0(0, 0, 0);
        const Spectrum ref = en.irradiance(0, points[k], ReceiverSide::front, r0, nullptr);
        std::vector<double> d[3];
        IntegratorStats st;
        for (int s = 0; s < n; ++s) {
            SampleRng rng(static_cast<std::uint64_t>(s), k, 0);
            const Spectrum e = bd.irradiance(0, points[k], ReceiverSide::front, rng, &st);
            for (int ch = 0; ch < 3; ++ch)
                d[ch].push_back(e[ch] - ref[ch]);
        }
        selected += static_cast<double>(st.tuples_solved) / n;
        // Conservativeness: f_T <= I B_T for every entry of the point's cell.
        const table::Table& t = ts.tables[0];
        const geometry::CellIndex ci =
            ts.scene.receivers[0].quad.cell_of_point(points[k], static_cast<int>(t.res()));
        const table::CellView cell = t.cell(static_cast<std::uint32_t>(ci.i),
                                            static_cast<std::uint32_t>(ci.j));
        entries += static_cast<double>(cell.size());
        for (std::size_t e = 0; e < cell.size(); ++e) {
            const Spectrum f =
                en.tuple_contribution(0, cell.tuples()[e], points[k], ReceiverSide::front,
                                      nullptr);
            for (int ch = 0; ch < 3; ++ch)
                EXPECT_LE(f[ch], intensity[ch] * cell.bounds()[e] * (1.0 + 1e-6))
                    << label << " point " << k << " entry " << e;
        }
        for (int ch = 0; ch < 3; ++ch) {
            const Moments m = moments(d[ch], std::fabs(ref[ch]));
            expect_unbiased(m, std::string(label) + " point " + std::to_string(k) +
                                   " channel " + std::to_string(ch));
            if (m.se > 0.0)
                max_z = std::max(max_z, std::fabs(m.mean / m.se));
        }
    }
    std::printf("[unbiased %s] 12 points x %d seeds: max |z| %.2f, mean entries/cell %.1f, "
                "mean tuples solved/lookup %.2f\n",
                label, n, max_z, entries / 12.0, selected / 12.0);
}

// Cell average: x uniform in the cell per seed, D = bounded(x) - enumerate(x).
void check_cells(const Case& c, const table::GammaChoice& gamma, const char* label) {
    IntegratorOptions eo, bo;
    eo.mode = RenderMode::enumerate;
    bo.gamma = gamma;
    const auto& ts = *c.ts;
    const CausticEstimator en(ts.scene, *ts.embree, ts.tables, eo);
    const CausticEstimator bd(ts.scene, *ts.embree, ts.tables, bo);
    const table::Table& t = ts.tables[0];
    const int res = static_cast<int>(t.res());
    // The 3 cells with the most entries of P_T < 1.
    std::vector<std::pair<std::size_t, int>> cells;
    for (int j = 0; j < res; ++j)
        for (int i = 0; i < res; ++i) {
            const table::CellSampler s(
                t.cell(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)), gamma);
            std::size_t below = 0;
            for (std::size_t k = 0; k < s.size(); ++k)
                below += s.probability(k) < 1.0;
            cells.push_back({below, j * res + i});
        }
    std::sort(cells.rbegin(), cells.rend());
    constexpr int n = 600;
    for (int q = 0; q < 3; ++q) {
        const geometry::CellIndex ci{cells[static_cast<std::size_t>(q)].second % res,
                                     cells[static_cast<std::size_t>(q)].second / res};
        const Vec2 lo = geometry::Receiver::cell_lower(ci, res);
        std::vector<double> d[3];
        double scale = 0.0;
        for (int s = 0; s < n; ++s) {
            SampleRng rng(static_cast<std::uint64_t>(s), 1000 + static_cast<std::uint64_t>(q), 0);
            const Vec2 uv = lo + Vec2(rng.uniform(), rng.uniform()) / static_cast<double>(res);
            const Vec3 x = ts.scene.receivers[0].quad.point(uv);
            const Spectrum ref = en.irradiance(0, x, ReceiverSide::front, rng, nullptr);
            const Spectrum e = bd.irradiance(0, x, ReceiverSide::front, rng, nullptr);
            for (int ch = 0; ch < 3; ++ch)
                d[ch].push_back(e[ch] - ref[ch]);
            scale += std::fabs(ref.x) / n;
        }
        EXPECT_GT(scale, 0.0) << label << " cell " << q;
        for (int ch = 0; ch < 3; ++ch)
            expect_unbiased(moments(d[ch], scale), std::string(label) + " cell " +
                                                       std::to_string(q) + " channel " +
                                                       std::to_string(ch));
        std::printf("[unbiased %s] cell (%d,%d) P<1 entries %zu: mean E %.4g, mean D %.3g, "
                    "se %.3g\n", label, ci.i, ci.j, cells[static_cast<std::size_t>(q)].first,
                    scale, moments(d[0], scale).mean, moments(d[0], scale).se);
    }
}

TEST(CausticEstimatorUnbiased, WavyGoldSheetReflection) {
    testing::TempDir dir;
    const Case c = make_case(reflect_scene(), ct::wavy_sheet(6, 0.08), dir);
    ASSERT_TRUE(c.ts);
    check_points(c, table::GammaChoice{table::GammaChoice::fixed, c.gamma}, "R fixed");
    check_points(c, table::GammaChoice{table::GammaChoice::expected_samples, 1.5},
                 "R expected_samples");
    check_cells(c, table::GammaChoice{table::GammaChoice::fixed, c.gamma}, "R fixed");
}

TEST(CausticEstimatorUnbiased, WavyGlassSurfaceRefraction) {
    testing::TempDir dir;
    const Case c =
        make_case(refract_scene(), ct::wavy_sheet(4, 0.08, 1.0, Vec3(0.0, 1.0, 0.0)), dir);
    ASSERT_TRUE(c.ts);
    EXPECT_EQ(c.ts->tables[0].chain(), scene::Chain::T);
    check_points(c, table::GammaChoice{table::GammaChoice::fixed, c.gamma}, "T fixed");
    check_cells(c, table::GammaChoice{table::GammaChoice::fixed, c.gamma}, "T fixed");
}

}  // namespace
}  // namespace caustics::render
