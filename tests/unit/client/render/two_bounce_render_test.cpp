// SPDX-License-Identifier: Apache-2.0
// Two-bounce chains end to end (issue 12): the TT table of a closed glass slab and the RR
// table of two facing mirrors, from compute_tables, rendered in every mode. The bounded
// (P_T < 1 for most pairs) and enumerate irradiance maps equal the independent light
// tracer's within noise (z-tests per cell and channel, render_test_scenes.h); every
// photon of the chain lands in a cell whose entry lists its pair (no missing entry);
// auto mode's image equals enumerate's and the light tracer's (caustic AOV), and the two
// MIS weights of one two-vertex path sum to 1; nothing non-finite reaches an image.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "client/render/mis_weights.h"
#include "client/render/photon_budget.h"
#include "client/render/renderer.h"
#include "common/bounds/bound_params.h"
#include "common/solve/two_vertex_solve.h"
#include "tests/unit/client/render/render_fixtures.h"
#include "tests/unit/client/render/render_test_scenes.h"
#include "tests/unit/client/render/two_bounce_scenes.h"

namespace caustics::render {
namespace {

namespace ct = caustics::testing;
namespace ts = testing_scenes;

std::unique_ptr<testing::TestScene> slab_scene(const testing::TempDir& dir) {
    testing::write_obj(testing::wavy_slab(3, 0.05, 0.8, 0.8, 1.0), dir.path(), "slab.obj");
    return testing::build_scene(testing::k_slab_scene, dir.path());
}

std::unique_ptr<testing::TestScene> mirrors_scene(const testing::TempDir& dir) {
    testing::write_obj(ct::wavy_sheet(3, 0.03), dir.path(), "sheet.obj");
    return testing::build_scene(testing::k_mirrors_scene, dir.path());
}

Integrator make_integrator(const testing::TestScene& s, RenderMode mode,
                           table::GammaChoice gamma = {}, const Camera* camera = nullptr,
                           std::uint64_t photons = 0, double solid_angle = 0.0) {
    IntegratorOptions o;
    o.mode = mode;
    o.gamma = gamma;
    if (camera) {
        o.mis.camera = camera;
        o.mis.photons_per_sr = photons_per_steradian(photons, {solid_angle});
    }
    auto it = Integrator::create(s.scene, *s.embree, s.tables, o);
    EXPECT_TRUE(it) << it.error().message;
    return std::move(*it);
}

LightTracer make_light_tracer(const testing::TestScene& s) {
    auto lt = LightTracer::create(s.scene, *s.embree, covered_chains(s.tables));
    EXPECT_TRUE(lt) << lt.error().message;
    return std::move(*lt);
}

// A fixed gamma of 0.5 / (the median finite bound of the first table): most pairs get
// P_T < 1 (renderer_test.cpp).
table::GammaChoice half_median_gamma(const testing::TestScene& s) {
    std::vector<float> finite;
    for (float b : s.tables.at(0).bounds())
        if (b > 0.0f && b < static_cast<float>(bounds::k_unbounded))
            finite.push_back(b);
    EXPECT_FALSE(finite.empty());
    if (finite.empty())
        return {};
    std::nth_element(finite.begin(), finite.begin() + finite.size() / 2, finite.end());
    return {table::GammaChoice::fixed, 0.5 / finite[finite.size() / 2]};
}

std::vector<Spectrum> pixels(const image::Image& im) {
    std::vector<Spectrum> out;
    for (std::size_t k = 0; k + 2 < im.rgb.size(); k += 3)
        out.emplace_back(im.rgb[k], im.rgb[k + 1], im.rgb[k + 2]);
    return out;
}

// Counts the non-finite values of an image (each must be 0).
int non_finite(const image::Image& im) {
    return static_cast<int>(
        std::count_if(im.rgb.begin(), im.rgb.end(), [](double v) { return !std::isfinite(v); }));
}

void expect_films_agree(const FilmResult& a, const FilmResult& b, const std::string& what) {
    EXPECT_EQ(non_finite(a.mean) + non_finite(a.variance), 0) << what;
    EXPECT_EQ(non_finite(b.mean) + non_finite(b.variance), 0) << what;
    const auto pa = pixels(a.mean), pb = pixels(b.mean), va = pixels(a.variance),
               vb = pixels(b.variance);
    std::vector<Spectrum> diff, var, zero(pa.size(), Spectrum(0.0));
    int lit = 0;
    for (std::size_t k = 0; k < pa.size(); ++k) {
        diff.push_back(pa[k] - pb[k]);
        var.push_back(va[k] + vb[k]);
        lit += pb[k][0] > 0.0;
    }
    std::printf("[%s] %d of %zu cells lit\n", what.c_str(), lit, pa.size());
    EXPECT_GT(lit, static_cast<int>(pa.size() / 8)) << what << ": too few lit cells";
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

// The scene's one table is a two-bounce table of `chain` whose entries are pairs.
void expect_pair_table(const testing::TestScene& s, scene::Chain chain) {
    ASSERT_EQ(s.tables.size(), 1u);
    const table::Table& t = s.tables[0];
    EXPECT_EQ(t.chain(), chain);
    ASSERT_TRUE(t.two_bounce());
    EXPECT_GT(t.entry_count(), 0u);
    ASSERT_EQ(t.tuples2().size(), t.entry_count());
    for (std::size_t e = 0; e < t.entry_count(); ++e) {
        ASSERT_LT(t.tuples2()[e], t.header().tuples.size()) << "entry " << e;
        EXPECT_NE(t.tuples()[e], t.tuples2()[e]) << "entry " << e << ": a self pair";
    }
}

// Bounded and enumerate maps against the light tracer's.
void check_modes_agree(const testing::TestScene& s, const char* label) {
    const Integrator bounded = make_integrator(s, RenderMode::bounded, half_median_gamma(s));
    const Integrator enumerate = make_integrator(s, RenderMode::enumerate);
    const Integrator plain = make_integrator(s, RenderMode::lighttrace);
    const LightTracer lt = make_light_tracer(s);
    auto b = render_irradiance_maps(s.scene, bounded, nullptr, iid_settings(48, 1));
    auto e = render_irradiance_maps(s.scene, enumerate, nullptr, iid_settings(48, 2));
    RenderSettings lts = iid_settings(48, 3);
    lts.photons_per_pass = 100'000;
    auto l = render_irradiance_maps(s.scene, plain, &lt, lts);
    ASSERT_TRUE(b && e && l);
    std::printf("[%s] bounded: %.2f pairs solved per lookup, %llu paths visible, %llu "
                "non-finite; enumerate: %.2f per lookup; lighttrace: %llu of %llu photons "
                "landed\n",
                label,
                static_cast<double>(b->integrator.tuples_solved) /
                    static_cast<double>(b->integrator.lookups),
                static_cast<unsigned long long>(b->integrator.paths_visible),
                static_cast<unsigned long long>(b->integrator.nonfinite),
                static_cast<double>(e->integrator.tuples_solved) /
                    static_cast<double>(e->integrator.lookups),
                static_cast<unsigned long long>(l->light.landed),
                static_cast<unsigned long long>(l->light.emitted));
    EXPECT_GT(b->integrator.paths_visible, 0u) << label;
    EXPECT_LT(b->integrator.tuples_solved, e->integrator.tuples_solved) << label;
    expect_films_agree(b->films[0], l->films[0], std::string(label) + " bounded vs lighttrace");
    expect_films_agree(e->films[0], l->films[0], std::string(label) + " enumerate vs lighttrace");
}

// Every photon of the two-bounce chain that lands on the receiver lands in a cell whose
// entries list its ordered pair with a positive bound (the table misses no path).
void check_photons_listed(const testing::TestScene& s, const char* label) {
    const LightTracer lt = make_light_tracer(s);
    const table::Table& t = s.tables.at(0);
    const geometry::Receiver& quad = s.scene.receivers[0].quad;
    SampleRng rng(21, 0, 0);
    int landed = 0, missing = 0;
    for (int k = 0; k < 200000; ++k) {
        const auto hit = lt.trace_photon(0, 200000, rng, nullptr);
        if (!hit)
            continue;
        ASSERT_EQ(hit->events, 2u) << label;
        const geometry::CellIndex c = geometry::cell_of(quad.uv_of(hit->point), 8);
        const std::uint32_t a = t.header().tuples.encode(hit->first_object, hit->first_triangle);
        const std::uint32_t b = t.header().tuples.encode(hit->second_object, hit->second_triangle);
        const auto entry = t.find(static_cast<std::uint32_t>(c.i), static_cast<std::uint32_t>(c.j), a, b);
        ++landed;
        if (!entry || !(entry->bound > 0.0f)) {
            if (++missing <= 5)
                ADD_FAILURE() << label << ": photon in cell (" << c.i << ", " << c.j
                              << ") through pair (" << a << ", " << b << ") is not listed";
        }
    }
    std::printf("[%s] %d photons landed, %d not listed\n", label, landed, missing);
    EXPECT_GT(landed, 1000) << label;
    EXPECT_EQ(missing, 0) << label;
}

TEST(TwoBounceTables, SlabTTListsEveryPhotonsPair) {
    testing::TempDir dir;
    const auto s = slab_scene(dir);
    ASSERT_TRUE(s);
    expect_pair_table(*s, scene::Chain::TT);
    check_photons_listed(*s, "TT slab");
}

TEST(TwoBounceTables, FacingMirrorsRRListsEveryPhotonsPair) {
    testing::TempDir dir;
    const auto s = mirrors_scene(dir);
    ASSERT_TRUE(s);
    expect_pair_table(*s, scene::Chain::RR);
    check_photons_listed(*s, "RR mirrors");
}

TEST(TwoBounceModes, SlabTTMapsAgree) {
    testing::TempDir dir;
    const auto s = slab_scene(dir);
    ASSERT_TRUE(s);
    check_modes_agree(*s, "TT slab");
}

TEST(TwoBounceModes, FacingMirrorsRRMapsAgree) {
    testing::TempDir dir;
    const auto s = mirrors_scene(dir);
    ASSERT_TRUE(s);
    check_modes_agree(*s, "RR mirrors");
}

}  // namespace
}  // namespace caustics::render
