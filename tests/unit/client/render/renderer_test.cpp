// SPDX-License-Identifier: Apache-2.0
// The render driver: the three modes estimate the same caustic (bounded and enumerate
// irradiance maps against the independent light tracer on a wavy gold sheet (R) and a
// wavy glass surface (T); the caustic AOV of camera images, bounded against lighttrace
// splats), the photon map of a flat mirror against its closed form, tiles that sum to
// the whole image for any thread count, the time budget and settings checks.
//
// Statistics: every pass is an independent estimate (cells use i.i.d. points here,
// stratified_cells = false), so the film's variance of the mean is unbiased; two
// independent films a, b are compared per cell and channel by z = (a - b) /
// sqrt(var_a + var_b) with the thresholds of render_test_scenes.h (|z| < 4.5 and a
// chi-square bound).
#include "client/render/renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "common/bounds/bound_params.h"
#include "tests/support/procedural_meshes.h"
#include "tests/unit/client/render/render_fixtures.h"
#include "tests/unit/client/render/render_test_scenes.h"

namespace caustics::render {
namespace {

namespace ct = caustics::testing;
namespace ts = testing_scenes;

// A wavy gold sheet at y = 0 (6 x 6 quads over [-1, 1]^2, amplitude 0.03: curved, but no
// caustic fold reaches the receiver), light above it, ceiling receiver y = 2 facing down
// inside the reflected footprint (so no cell holds a thin lit sliver that uniform cell
// points would rarely hit), and a camera below the ceiling looking up at it.
constexpr const char* k_reflect_scene = R"({
  "format": "caustics-scene/1",
  "camera": {"eye": [0.4, 0.4, 1.6], "target": [0, 2, 0], "up": [0, 1, 0], "fov_deg": 60,
             "width": 16, "height": 12},
  "lights": [{"type": "point", "position": [0.2, 1.0, 0.1], "intensity": [10, 20, 30]}],
  "materials": {
    "gold": {"type": "conductor", "eta": [0.143, 0.375, 1.442], "k": [3.982, 2.385, 1.603]},
    "wall": {"type": "diffuse", "albedo": [0.5, 0.6, 0.7]}
  },
  "objects": [
    {"mesh": "sheet.obj", "material": "gold"},
    {"quad": {"origin": [-1.5, 2, -1.5], "edge_u": [3, 0, 0], "edge_v": [0, 0, 3]},
     "material": "wall", "receiver": true}
  ],
  "caustics": {"effects": "auto", "grid_resolution": 8, "alpha": 2.0, "sigma": 1e-4,
               "min_box": 1e-2, "tolerance": 0.5}
})";

// A wavy glass surface at y = 1 (one interface over [-1, 1]^2), light above, floor
// receiver below, inside the refracted footprint.
constexpr const char* k_refract_scene = R"({
  "format": "caustics-scene/1",
  "lights": [{"type": "point", "position": [0.2, 2.0, 0.1], "intensity": [10, 20, 30]}],
  "materials": {
    "glass": {"type": "dielectric", "ior": 1.5},
    "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"mesh": "sheet.obj", "material": "glass"},
    {"quad": {"origin": [-1, 0, 1], "edge_u": [2, 0, 0], "edge_v": [0, 0, -2]},
     "material": "floor", "receiver": true}
  ],
  "caustics": {"effects": "auto", "grid_resolution": 8, "alpha": 2.0, "sigma": 1e-4,
               "min_box": 1e-2, "tolerance": 0.5}
})";

std::unique_ptr<testing::TestScene> make_scene(const char* json, const geometry::Mesh& sheet,
                                               const testing::TempDir& dir) {
    testing::write_obj(sheet, dir.path(), "sheet.obj");
    return testing::build_scene(json, dir.path());
}

Integrator make_integrator(const testing::TestScene& s, RenderMode mode,
                           table::GammaChoice gamma = {}) {
    IntegratorOptions o;
    o.mode = mode;
    o.gamma = gamma;
    auto it = Integrator::create(s.scene, *s.embree, s.tables, o);
    EXPECT_TRUE(it) << it.error().message;
    return std::move(*it);
}

LightTracer make_light_tracer(const testing::TestScene& s) {
    auto lt = LightTracer::create(s.scene, *s.embree, covered_chains(s.tables));
    EXPECT_TRUE(lt) << lt.error().message;
    return std::move(*lt);
}

std::vector<Spectrum> pixels(const image::Image& im) {
    std::vector<Spectrum> out;
    for (std::size_t k = 0; k + 2 < im.rgb.size(); k += 3)
        out.emplace_back(im.rgb[k], im.rgb[k + 1], im.rgb[k + 2]);
    return out;
}

// z-test of film a against film b (both with variances; see the file comment).
void expect_films_agree(const image::Image& a, const image::Image& var_a,
                        const image::Image& b, const image::Image& var_b,
                        const std::string& what) {
    const auto pa = pixels(a), pb = pixels(b), va = pixels(var_a), vb = pixels(var_b);
    std::vector<Spectrum> diff, var, zero(pa.size(), Spectrum(0.0));
    int lit = 0;
    for (std::size_t k = 0; k < pa.size(); ++k) {
        diff.push_back(pa[k] - pb[k]);
        var.push_back(va[k] + vb[k]);
        lit += pb[k][0] > 0.0;
    }
    EXPECT_GT(lit, static_cast<int>(pa.size() / 4)) << what << ": too few lit cells";
    ts::expect_z_match(diff, var, zero, what);
}

RenderSettings iid_settings(int spp, std::uint64_t seed) {
    RenderSettings s;
    s.spp = spp;
    s.seed = seed;
    s.threads = 2;
    s.stratified_cells = false;
    s.progress = false;
    return s;
}

// Returns a fixed gamma of 0.5 / (the median finite bound of the first table), so that
// most entries have P_T < 1 (and none the 1e-15 floor that a per-cell rule could give
// next to unbounded entries, which 64 passes could never sample).
table::GammaChoice half_median_gamma(const testing::TestScene& s) {
    std::vector<float> finite;
    for (float b : s.tables.at(0).bounds())
        if (b > 0.0f && b < static_cast<float>(bounds::k_unbounded))
            finite.push_back(b);
    EXPECT_FALSE(finite.empty());
    std::nth_element(finite.begin(), finite.begin() + finite.size() / 2, finite.end());
    return {table::GammaChoice::fixed, 0.5 / finite[finite.size() / 2]};
}

// Bounded (P_T < 1 for most entries) and enumerate maps against the light tracer's.
void check_modes_agree(const testing::TestScene& s, const char* label) {
    const Integrator bounded = make_integrator(s, RenderMode::bounded, half_median_gamma(s));
    const Integrator enumerate = make_integrator(s, RenderMode::enumerate);
    const Integrator plain = make_integrator(s, RenderMode::lighttrace);
    const LightTracer lt = make_light_tracer(s);
    auto b = render_irradiance_maps(s.scene, bounded, nullptr, iid_settings(64, 1));
    auto e = render_irradiance_maps(s.scene, enumerate, nullptr, iid_settings(64, 2));
    RenderSettings lts = iid_settings(64, 3);
    lts.photons_per_pass = 100'000;
    auto l = render_irradiance_maps(s.scene, plain, &lt, lts);
    ASSERT_TRUE(b && e && l);
    const FilmResult& fb = b->films[0], &fe = e->films[0], &fl = l->films[0];
    std::printf("[%s] bounded: %.2f tuples solved per lookup; lighttrace: %llu of %llu "
                "photons landed\n",
                label,
                static_cast<double>(b->integrator.tuples_solved) /
                    static_cast<double>(b->integrator.lookups),
                static_cast<unsigned long long>(l->light.landed),
                static_cast<unsigned long long>(l->light.emitted));
    // The bounded draws really are random: fewer solves than enumerate.
    EXPECT_LT(b->integrator.tuples_solved, e->integrator.tuples_solved);
    expect_films_agree(fb.mean, fb.variance, fl.mean, fl.variance,
                       std::string(label) + " bounded vs lighttrace");
    expect_films_agree(fe.mean, fe.variance, fl.mean, fl.variance,
                       std::string(label) + " enumerate vs lighttrace");
}

TEST(RendererModes, WavyGoldSheetMapsAgree) {
    testing::TempDir dir;
    const auto s = make_scene(k_reflect_scene, ct::wavy_sheet(6, 0.03), dir);
    ASSERT_TRUE(s);
    check_modes_agree(*s, "R");
}

TEST(RendererModes, WavyGlassSurfaceMapsAgree) {
    testing::TempDir dir;
    const auto s =
        make_scene(k_refract_scene, ct::wavy_sheet(4, 0.03, 1.0, Vec3(0.0, 1.0, 0.0)), dir);
    ASSERT_TRUE(s);
    ASSERT_EQ(s->tables.size(), 1u);
    EXPECT_EQ(s->tables[0].chain(), scene::Chain::T);
    check_modes_agree(*s, "T");
}

TEST(RendererModes, CameraImageOfBoundedEqualsLightTracerSplats) {
    // The camera sees only the ceiling (never the sheet), so both totals are direct
    // light plus the caustic at directly seen receiver points: camera-side tuple
    // sampling in one, photon splats with the importance W_e in the other.
    testing::TempDir dir;
    const auto s = make_scene(k_reflect_scene, ct::wavy_sheet(6, 0.03), dir);
    ASSERT_TRUE(s);
    auto camera = Camera::create(s->scene.camera);
    ASSERT_TRUE(camera);
    const Integrator bounded = make_integrator(*s, RenderMode::bounded, half_median_gamma(*s));
    const Integrator plain = make_integrator(*s, RenderMode::lighttrace);
    const LightTracer lt = make_light_tracer(*s);
    auto b = render_image(*camera, bounded, nullptr, iid_settings(256, 4));
    RenderSettings lts = iid_settings(256, 5);
    lts.photons_per_pass = 20'000;
    auto l = render_image(*camera, plain, &lt, lts);
    ASSERT_TRUE(b && l);
    expect_films_agree(b->films[0].mean, b->films[0].variance, l->films[0].mean,
                       l->films[0].variance, "camera image total");
    // The caustic is a real part of it: a twentieth of the image's light at least.
    double caustic = 0.0, total = 0.0;
    for (std::size_t k = 0; k < l->films[0].mean.rgb.size(); ++k) {
        caustic += l->films[0].caustic.rgb[k];
        total += l->films[0].mean.rgb[k];
    }
    EXPECT_GT(caustic, 0.05 * total);
    EXPECT_GT(l->light.splatted, 1000u);
}

TEST(RendererPhotons, FlatMirrorMapMatchesClosedForm) {
    // The light tracer test's flat gold mirror, through the renderer's cell deposits
    // (flux / (N A_cell)) and its variance over passes.
    const scene::Scene sc = ts::load_scene_text(ts::mirror_scene(true, false, "\"auto\""));
    auto embree = EmbreeScene::build(sc);
    ASSERT_TRUE(embree);
    auto lt = LightTracer::create(sc, *embree, covered_chains(sc));
    ASSERT_TRUE(lt);
    IntegratorOptions options;
    options.mode = RenderMode::lighttrace;
    auto plain = Integrator::create(sc, *embree, {}, options);
    ASSERT_TRUE(plain);
    RenderSettings settings = iid_settings(40, 9);
    settings.photons_per_pass = 100'000;
    auto maps = render_irradiance_maps(sc, *plain, &*lt, settings);
    ASSERT_TRUE(maps);
    ASSERT_EQ(maps->passes, 40);
    const Vec3 mirrored(0.9, 0.9, 0.2), intensity(5, 4, 3);
    std::vector<Spectrum> expected;
    for (int j = 0; j < 8; ++j)
        for (int i = 0; i < 8; ++i)
            expected.push_back(ts::gauss_cell_mean(sc.receivers[0].quad, 8, i, j, [&](const Vec3& x) {
                const double r = glm::length(x - mirrored), cos = 0.9 / r;
                return fresnel_conductor(cos, sc.materials[0].eta, sc.materials[0].k) *
                       intensity * (cos / (r * r));
            }));
    ts::expect_z_match(pixels(maps->films[0].mean), pixels(maps->films[0].variance),
                       expected, "flat mirror photon map");
}

TEST(RendererTiles, RowsPartitionTheImage) {
    for (int rows : {1, 2, 7, 12, 360})
        for (int n = 1; n <= 9; ++n) {
            int next = 0;
            for (int i = 0; i < n; ++i) {
                const RowRange r = tile_rows(TileSpec{i, n}, rows);
                EXPECT_EQ(r.first, next) << rows << " rows, tile " << i << "/" << n;
                EXPECT_LE(r.first, r.last);
                next = r.last;
            }
            EXPECT_EQ(next, rows);
        }
}

TEST(RendererTiles, PartsSumToTheWholeImageForAnyThreadCount) {
    testing::TempDir dir;
    const auto s = make_scene(k_reflect_scene, ct::wavy_sheet(6, 0.03), dir);
    ASSERT_TRUE(s);
    auto camera = Camera::create(s->scene.camera);
    ASSERT_TRUE(camera);
    const Integrator bounded = make_integrator(*s, RenderMode::bounded, half_median_gamma(*s));
    const Integrator plain = make_integrator(*s, RenderMode::lighttrace);
    const LightTracer lt = make_light_tracer(*s);
    for (const LightTracer* tracer : {static_cast<const LightTracer*>(nullptr), &lt}) {
        const Integrator& it = tracer ? plain : bounded;
        RenderSettings whole = iid_settings(3, 7);
        whole.photons_per_pass = 30'000;
        whole.tile_size = 5;
        auto full = render_image(*camera, it, tracer, whole);
        ASSERT_TRUE(full);
        image::Image sum = image::Image::zeros(camera->width(), camera->height());
        image::Image caustic_sum = sum;
        for (int i = 0; i < 3; ++i) {
            RenderSettings part = whole;
            part.threads = 1;
            part.tile_size = 7;
            part.tile = TileSpec{i, 3};
            auto r = render_image(*camera, it, tracer, part);
            ASSERT_TRUE(r);
            const FilmResult& f = r->films[0];
            EXPECT_EQ(f.rows.first, tile_rows(part.tile, camera->height()).first);
            for (std::size_t k = 0; k < sum.rgb.size(); ++k) {
                const int row = static_cast<int>(k / 3 / static_cast<std::size_t>(camera->width()));
                if (row < f.rows.first || row >= f.rows.last) {
                    EXPECT_EQ(f.mean.rgb[k], 0.0f);
                    EXPECT_EQ(f.caustic.rgb[k], 0.0f);
                }
                sum.rgb[k] += f.mean.rgb[k];
                caustic_sum.rgb[k] += f.caustic.rgb[k];
            }
        }
        // Bitwise: the same samples and photons, each pixel from exactly one part.
        EXPECT_EQ(sum, full->films[0].mean) << (tracer ? "lighttrace" : "bounded");
        EXPECT_EQ(caustic_sum, full->films[0].caustic);
        // Another seed gives another image.
        whole.seed = 8;
        auto other = render_image(*camera, it, tracer, whole);
        ASSERT_TRUE(other);
        EXPECT_NE(other->films[0].mean, full->films[0].mean);
    }
}

TEST(RendererPasses, TimeBudgetRendersWholePassesAndSettingsAreChecked) {
    testing::TempDir dir;
    const auto s = make_scene(k_reflect_scene, ct::wavy_sheet(6, 0.03), dir);
    ASSERT_TRUE(s);
    const Integrator bounded = make_integrator(*s, RenderMode::bounded, half_median_gamma(*s));
    RenderSettings settings = iid_settings(1000, 1);
    // A budget far below one pass: exactly the one pass that always runs.
    settings.time_budget = 1e-9;
    auto maps = render_irradiance_maps(s->scene, bounded, nullptr, settings);
    ASSERT_TRUE(maps);
    EXPECT_EQ(maps->passes, 1);
    for (float v : maps->films[0].variance.rgb)
        EXPECT_EQ(v, 0.0f);  // one pass: no variance estimate
    settings.time_budget = 0.0;
    settings.spp = 0;
    EXPECT_FALSE(render_irradiance_maps(s->scene, bounded, nullptr, settings));
    settings.spp = 1;
    settings.tile = TileSpec{3, 3};
    auto bad = render_irradiance_maps(s->scene, bounded, nullptr, settings);
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.error().message.find("tile 3/3"), std::string::npos);
}

}  // namespace
}  // namespace caustics::render
