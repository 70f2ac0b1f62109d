// SPDX-License-Identifier: Apache-2.0
// Golden image: a short render of tests/golden/scene.json (a wavy gold sheet standing on a
// floor, 32 x 32 pixels: direct light, shadow, the caustic on the floor and the floor seen
// in the sheet) against reference.exr, a long enumerate render of the same scene
// (README.md here says how it was made).
//
// Tolerance from the measured variance, not a fixed epsilon: per pixel and channel
//   z = (test - ref) / sqrt(var_test + var_ref),
// var_ref = the reference's variance AOV (of its mean over N_ref passes) and var_test =
// max(the test film's own variance of the mean, sigma^2 / spp_test), sigma^2 = var_ref *
// N_ref the per-sample variance of the enumerate estimator measured by the reference
// (the max guards pixels where a short render saw no spread by chance; bounded mode's
// tuple sampling only adds to sigma^2, which its own estimate carries). |z| < 5 for each
// of the 3072 values (Bonferroni: family-wise false alarm below 0.2% for normal z) and
// sum z^2 below chi-square mean + 6 sd per channel. A wrong estimator (a lost factor,
// missed paths, a changed convention) moves many pixels by many sigma; the thresholds
// are wide enough that the seeded test does not flip on a harmless change of samples.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "client/image/exr_io.h"
#include "client/render/camera.h"
#include "client/render/embree_scene.h"
#include "client/render/integrator.h"
#include "client/render/renderer.h"
#include "common/bounds/table_compute.h"
#include "common/scene/scene.h"

namespace caustics::render {
namespace {

const std::string k_dir = CAUSTICS_GOLDEN_DIR;

struct Golden {
    scene::Scene scene;
    std::unique_ptr<EmbreeScene> embree;
    std::vector<table::Table> tables;
    image::ExrImage reference;
    double reference_spp = 0.0;
};

std::unique_ptr<Golden> load_golden() {
    auto g = std::make_unique<Golden>();
    auto sc = scene::load_scene(k_dir + "/scene.json");
    if (!sc) {
        ADD_FAILURE() << sc.error().message;
        return nullptr;
    }
    g->scene = std::move(*sc);
    auto em = EmbreeScene::build(g->scene, "threads=2");
    if (!em) {
        ADD_FAILURE() << em.error().message;
        return nullptr;
    }
    g->embree = std::make_unique<EmbreeScene>(std::move(*em));
    bounds::ComputeOptions options;
    options.threads = 2;
    options.progress = false;
    auto tables = bounds::compute_tables(g->scene, options);
    if (!tables) {
        ADD_FAILURE() << tables.error().message;
        return nullptr;
    }
    g->tables = std::move(tables->tables);
    auto ref = image::read_exr(k_dir + "/reference.exr");
    if (!ref) {
        ADD_FAILURE() << ref.error().message;
        return nullptr;
    }
    g->reference = std::move(*ref);
    for (const auto& [name, value] : g->reference.attributes.numbers)
        if (name == "spp")
            g->reference_spp = value;
    for (const auto& [name, value] : g->reference.attributes.strings) {
        if (name == "mode") {
            EXPECT_EQ(value, "enumerate") << "reference.exr is not an enumerate render";
        }
    }
    EXPECT_GE(g->reference_spp, 1024.0);
    return g;
}

const image::Image* aov(const image::ExrImage& exr, const std::string& name) {
    for (const auto& [n, im] : exr.aovs)
        if (n == name)
            return &im;
    return nullptr;
}

void compare(const Golden& g, const RenderResult& test, int spp, const std::string& what) {
    const image::Image& ref = g.reference.rgb;
    const image::Image* ref_var = aov(g.reference, "variance");
    ASSERT_NE(ref_var, nullptr) << "reference.exr has no variance layer";
    const FilmResult& film = test.films[0];
    ASSERT_EQ(film.mean.width, ref.width);
    ASSERT_EQ(film.mean.height, ref.height);
    double max_z = 0.0;
    for (int ch = 0; ch < 3; ++ch) {
        double chi2 = 0.0;
        int dof = 0;
        for (std::size_t p = 0; p * 3 < ref.rgb.size(); ++p) {
            const std::size_t k = 3 * p + static_cast<std::size_t>(ch);
            const double vr = ref_var->rgb[k];
            const double sigma2 = vr * g.reference_spp;
            const double vt = std::max<double>(film.variance.rgb[k], sigma2 / spp);
            const double d = film.mean.rgb[k] - ref.rgb[k];
            if (!(vr + vt > 0.0)) {
                EXPECT_EQ(film.mean.rgb[k], ref.rgb[k]) << what << " pixel " << p;
                continue;
            }
            const double z = d / std::sqrt(vr + vt);
            max_z = std::max(max_z, std::abs(z));
            chi2 += z * z;
            ++dof;
            EXPECT_LT(std::abs(z), 5.0) << what << ": pixel (" << p % 32 << ", " << p / 32
                                        << ") channel " << ch << ": " << film.mean.rgb[k]
                                        << " vs reference " << ref.rgb[k];
        }
        EXPECT_GT(dof, 300) << what << ": too few lit pixels";
        EXPECT_LT(chi2, dof + 6.0 * std::sqrt(2.0 * dof)) << what << " channel " << ch;
    }
    std::printf("[golden %s] %d spp: max |z| %.2f\n", what.c_str(), spp, max_z);
}

TEST(GoldenImage, WavyGoldSheetEnumerateAndBoundedMatchTheReference) {
    const auto g = load_golden();
    ASSERT_TRUE(g);
    auto camera = Camera::create(g->scene.camera);
    ASSERT_TRUE(camera);
    for (RenderMode mode : {RenderMode::enumerate, RenderMode::bounded}) {
        IntegratorOptions options;
        options.mode = mode;
        options.gamma = {table::GammaChoice::fixed, g->scene.render.gamma};
        auto integrator = Integrator::create(g->scene, *g->embree, g->tables, options);
        ASSERT_TRUE(integrator) << integrator.error().message;
        RenderSettings settings;
        settings.spp = mode == RenderMode::enumerate ? 16 : 64;
        settings.seed = mode == RenderMode::enumerate ? 7 : 8;  // not the reference's
        settings.threads = 2;
        settings.progress = false;
        auto r = render_image(*camera, *integrator, nullptr, settings);
        ASSERT_TRUE(r) << r.error().message;
        compare(*g, *r, settings.spp, mode == RenderMode::enumerate ? "enumerate" : "bounded");
    }
}

}  // namespace
}  // namespace caustics::render
