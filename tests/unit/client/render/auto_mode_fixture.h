// SPDX-License-Identifier: Apache-2.0
// Scenes and fixture of the auto-mode tests: a wavy gold sheet (R) or glass surface (T)
// with a camera, its tables, the light tracer and integrators of each mode; the image
// statistics over independent runs (also used by two_bounce_auto_test.cpp).
#pragma once

#include <algorithm>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "client/render/integrator.h"
#include "client/render/light_tracer.h"
#include "client/render/mis_weights.h"
#include "client/render/renderer.h"
#include "common/bounds/bound_params.h"
#include "tests/unit/client/render/render_fixtures.h"
#include "tests/unit/client/render/render_test_scenes.h"

namespace caustics::render::testing {

// A wavy gold sheet at y = 0 lighting a ceiling receiver at y = 2 (renderer_test.cpp's R
// scene); the camera sees the ceiling directly (upper rows) and in the sheet (lower).
inline constexpr const char* k_auto_reflect_scene = R"({
  "format": "caustics-scene/1",
  "camera": {"eye": [0.3, 1.3, 1.5], "target": [0, 1.0, -0.3], "up": [0, 1, 0], "fov_deg": 90,
             "width": 8, "height": 6},
  "lights": [{"type": "point", "position": [0.2, 1.0, 0.1], "intensity": [10, 20, 30]}],
  "materials": {
    "gold": {"type": "conductor", "eta": [0.143, 0.375, 1.442], "k": [3.982, 2.385, 1.603]},
    "wall": {"type": "diffuse", "albedo": [0.5, 0.6, 0.7]}
  },
  "objects": [
    {"mesh": "sheet.obj", "material": "gold"},
    {"quad": {"origin": [-3, 2, -3], "edge_u": [6, 0, 0], "edge_v": [0, 0, 6]},
     "material": "wall", "receiver": true}
  ],
  "caustics": {"effects": "auto", "grid_resolution": 8, "alpha": 2.0, "sigma": 1e-4,
               "min_box": 1e-2, "tolerance": 0.5}
})";

// A wavy glass surface at y = 1 over a floor receiver; the camera below the glass.
inline constexpr const char* k_auto_refract_scene = R"({
  "format": "caustics-scene/1",
  "camera": {"eye": [0.2, 0.6, 1.2], "target": [0, 0, 0], "up": [0, 1, 0], "fov_deg": 60,
             "width": 8, "height": 6},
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

struct AutoFixture {
    testing::TempDir dir;
    std::unique_ptr<testing::TestScene> s;
    std::optional<Camera> camera;
    std::optional<LightTracer> tracer;

    // `sheet` is written as `file` (the scene's mesh).
    AutoFixture(const char* json, const geometry::Mesh& sheet, const char* file = "sheet.obj") {
        testing::write_obj(sheet, dir.path(), file);
        s = testing::build_scene(json, dir.path());
        auto c = Camera::create(s->scene.camera);
        camera = *c;
        // As caustics-render's auto mode: the tables' chains, then the area lights'.
        std::vector<CoveredChain> covered = covered_chains(s->tables);
        for (CoveredChain& c : area_covered_chains(s->scene))
            covered.push_back(std::move(c));
        auto lt = LightTracer::create(s->scene, *s->embree, std::move(covered));
        tracer = std::move(*lt);
        // gamma = 0.5 / (median finite bound): most tuples have P_T < 1 (renderer_test).
        std::vector<float> finite;
        for (float b : s->tables.at(0).bounds())
            if (b > 0.0f && b < static_cast<float>(bounds::k_unbounded))
                finite.push_back(b);
        std::nth_element(finite.begin(), finite.begin() + finite.size() / 2, finite.end());
        gamma = 0.5 / finite.at(finite.size() / 2);
    }
    double gamma = 1.0;

    Integrator integrator(RenderMode mode, std::uint64_t photons,
                          MisHeuristic h = MisHeuristic::balance) const {
        IntegratorOptions o;
        o.mode = mode;
        o.gamma = {table::GammaChoice::fixed, gamma};
        if (mode == RenderMode::automatic) {
            o.mis.heuristic = h;
            o.mis.camera = &*camera;
            o.mis.photons_per_sr =
                photons_per_steradian(photons, {tracer->cone(0).solid_angle});
            o.mis.area_photons = !s->scene.area_lights.empty();
        }
        auto it = Integrator::create(s->scene, *s->embree, s->tables, o);
        EXPECT_TRUE(it) << it.error().message;
        return std::move(*it);
    }
};

// Mean and variance of the mean over `runs` independent renders (seed = first + r) of
// the RGB and the caustic AOV, per pixel.
struct Layers {
    std::vector<Spectrum> rgb, rgb_var, caustic, caustic_var;
};

inline Layers over_runs(int runs, std::uint64_t first,
                 const std::function<RenderResult(std::uint64_t)>& render) {
    std::vector<std::vector<Spectrum>> a, c;
    for (int r = 0; r < runs; ++r) {
        const RenderResult res = render(first + static_cast<std::uint64_t>(r));
        const FilmResult& f = res.films.at(0);
        a.emplace_back();
        c.emplace_back();
        for (std::size_t k = 0; k + 2 < f.mean.rgb.size(); k += 3) {
            a.back().emplace_back(f.mean.rgb[k], f.mean.rgb[k + 1], f.mean.rgb[k + 2]);
            c.back().emplace_back(f.caustic.rgb[k], f.caustic.rgb[k + 1], f.caustic.rgb[k + 2]);
        }
    }
    Layers out;
    const auto stats = [&](const std::vector<std::vector<Spectrum>>& v,
                           std::vector<Spectrum>* mean, std::vector<Spectrum>* var) {
        for (std::size_t p = 0; p < v[0].size(); ++p) {
            Spectrum m(0.0), s2(0.0);
            for (const auto& run : v)
                m += run[p] / static_cast<double>(runs);
            for (const auto& run : v)
                s2 += (run[p] - m) * (run[p] - m) / static_cast<double>(runs - 1);
            mean->push_back(m);
            var->push_back(s2 / static_cast<double>(runs));
        }
    };
    stats(a, &out.rgb, &out.rgb_var);
    stats(c, &out.caustic, &out.caustic_var);
    return out;
}

// z-tests of the caustic AOV and, when `with_rgb`, the RGB of two independent estimates.
inline void expect_layers_agree(const Layers& a, const Layers& b, const std::string& what,
                         bool with_rgb) {
    std::vector<Spectrum> d, v, zero(a.rgb.size(), Spectrum(0.0));
    for (std::size_t p = 0; p < a.rgb.size() && with_rgb; ++p) {
        d.push_back(a.rgb[p] - b.rgb[p]);
        v.push_back(a.rgb_var[p] + b.rgb_var[p]);
    }
    if (with_rgb)
        testing_scenes::expect_z_match(d, v, zero, what + " RGB");
    d.clear();
    v.clear();
    int lit = 0;
    for (std::size_t p = 0; p < a.rgb.size(); ++p) {
        d.push_back(a.caustic[p] - b.caustic[p]);
        v.push_back(a.caustic_var[p] + b.caustic_var[p]);
        lit += b.caustic[p][0] > 0.0;
    }
    EXPECT_GT(lit, static_cast<int>(a.rgb.size() / 4)) << what << ": caustic barely lit";
    testing_scenes::expect_z_match(d, v, zero, what + " caustic AOV");
}

inline RenderSettings settings_of(int spp, std::uint64_t seed, std::uint64_t photons) {
    RenderSettings s;
    s.spp = spp;
    s.seed = seed;
    s.threads = 2;
    s.photons_per_pass = photons;
    s.progress = false;
    return s;
}

}  // namespace caustics::render::testing
