// SPDX-License-Identifier: Apache-2.0
// Integrator on a flat gold mirror under a diffuse ceiling receiver, against closed forms:
// the caustic irradiance F(cos) I cos(theta_x) / R^2 with R the distance to the mirrored
// light (inside the reflected footprint; exactly 0 outside it, behind an occluder and on
// the receiver's back side), in enumerate and bounded (P = 1) modes; determinism per
// (seed, stream, sample) across threads; argument checks of create().
#include "client/render/integrator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <thread>
#include <vector>

#include <glm/geometric.hpp>

#include "client/render/caustic_estimator.h"
#include "tests/unit/client/render/render_fixtures.h"

namespace caustics::render {
namespace {

using testing::build_scene;

// Mirror y = 0 over [-0.5, 0.5]^2 (normal +y), ceiling receiver y = 2 over [-2, 2]^2 facing
// down (normal -y), a black occluder y = 1.5 over x in [0.2, 0.8], z in [-0.3, 0.3].
constexpr const char* k_mirror_scene = R"({
  "format": "caustics-scene/1",
  "lights": [{"type": "point", "position": [0.3, 1.0, 0.2], "intensity": [10, 20, 30]}],
  "materials": {
    "gold": {"type": "conductor", "eta": [0.143, 0.375, 1.442], "k": [3.982, 2.385, 1.603]},
    "wall": {"type": "diffuse", "albedo": [0.5, 0.6, 0.7]},
    "black": {"type": "diffuse", "albedo": [0, 0, 0]}
  },
  "objects": [
    {"quad": {"origin": [-0.5, 0, -0.5], "edge_u": [0, 0, 1], "edge_v": [1, 0, 0]},
     "material": "gold"},
    {"quad": {"origin": [-2, 2, -2], "edge_u": [4, 0, 0], "edge_v": [0, 0, 4]},
     "material": "wall", "receiver": true},
    {"quad": {"origin": [0.2, 1.5, -0.3], "edge_u": [0.6, 0, 0], "edge_v": [0, 0, 0.6]},
     "material": "black"}
  ],
  "caustics": {"effects": "auto", "grid_resolution": 32, "alpha": 2.0, "sigma": 1e-4,
               "min_box": 1e-2, "tolerance": 0.5}
})";

const Vec3 k_light(0.3, 1.0, 0.2);
const Vec3 k_intensity(10, 20, 30);
const Vec3 k_eta(0.143, 0.375, 1.442), k_k(3.982, 2.385, 1.603);

bool in_occluder(const Vec3& p) {
    return p.x > 0.2 && p.x < 0.8 && p.z > -0.3 && p.z < 0.3;
}
// Distance of p (in y = 1.5) to the occluder's outline, in x or z.
double occluder_margin(const Vec3& p) {
    return std::min({std::fabs(p.x - 0.2), std::fabs(p.x - 0.8), std::fabs(p.z + 0.3),
                     std::fabs(p.z - 0.3)});
}

// Closed form at ceiling point x: the ray from the mirrored light L' = (Lx, -Ly, Lz)
// crosses y = 0 at the mirror point m; E = F(3 / R) I (3 / R) / R^2 if |m|_inf < 0.5 and the
// reflected segment misses the occluder, else 0. `margin` < 0 flags points too close
// to an edge (footprint, occluder, the mirror's diagonal) to classify.
struct Expected {
    Spectrum e{0.0};
    double margin = 0.0;
};
Expected mirror_closed_form(const Vec3& x) {
    const Vec3 lm(k_light.x, -k_light.y, k_light.z);
    const double r = glm::length(x - lm);
    const Vec3 m = lm + (x - lm) * (k_light.y / (x.y - lm.y));
    const Vec3 o = m + 0.75 * (x - m);  // where m -> x crosses y = 1.5
    Expected out;
    out.margin = std::min({std::fabs(0.5 - std::fabs(m.x)), std::fabs(0.5 - std::fabs(m.z)),
                           std::fabs(m.x - m.z), occluder_margin(o)});
    if (std::fabs(m.x) >= 0.5 || std::fabs(m.z) >= 0.5 || in_occluder(o))
        return out;
    const double c = (x.y - lm.y) / r;
    out.e = fresnel_conductor(c, k_eta, k_k) * k_intensity * (c / (r * r));
    return out;
}

void expect_near_spectrum(const Spectrum& got, const Spectrum& want, double rel,
                          const char* what, int k) {
    for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(got[c], want[c], rel * std::fabs(want[c]) + 1e-300)
            << what << " point " << k << " channel " << c;
}

TEST(IntegratorFlatMirror, CausticMatchesMirroredLightClosedForm) {
    testing::TempDir dir;
    auto ts = build_scene(k_mirror_scene, dir.path());
    ASSERT_TRUE(ts);
    ASSERT_EQ(ts->tables.size(), 1u);
    IntegratorOptions enum_opt;
    enum_opt.mode = RenderMode::enumerate;
    IntegratorOptions p1_opt;  // bounded, gamma = +inf: P = 1 for every B > 0
    p1_opt.gamma.value = INFINITY;
    auto en = Integrator::create(ts->scene, *ts->embree, ts->tables, enum_opt);
    auto p1 = Integrator::create(ts->scene, *ts->embree, ts->tables, p1_opt);
    ASSERT_TRUE(en && p1);
    const CausticEstimator back(ts->scene, *ts->embree, ts->tables, enum_opt);

    std::mt19937_64 gen(20250101);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    int inside = 0, dark = 0, shadowed = 0, skipped = 0;
    IntegratorStats st;
    for (int k = 0; k < 600; ++k) {
        const Vec3 x(-2.0 + 4.0 * u01(gen), 2.0, -2.0 + 4.0 * u01(gen));
        const Expected want = mirror_closed_form(x);
        if (want.margin < 1e-6) {
            ++skipped;
            continue;
        }
        SampleRng rng(1, static_cast<std::uint64_t>(k), 0);
        const Spectrum a = en->caustic_irradiance(0, x, rng, &st);
        const Spectrum b = p1->caustic_irradiance(0, x, rng, &st);
        expect_near_spectrum(a, want.e, 1e-9, "enumerate", k);
        expect_near_spectrum(b, want.e, 1e-9, "bounded P=1", k);
        // The same light reaches the ceiling's front only: its back side sees nothing.
        EXPECT_EQ(back.irradiance(0, x, ReceiverSide::back, rng, nullptr), Spectrum(0.0));
        if (want.e.x > 0.0) {
            ++inside;
        } else {
            const Vec3 lm(k_light.x, -k_light.y, k_light.z);
            const Vec3 m = lm + (x - lm) * (k_light.y / (x.y - lm.y));
            (std::fabs(m.x) < 0.5 && std::fabs(m.z) < 0.5 ? shadowed : dark)++;
            EXPECT_EQ(a, Spectrum(0.0)) << "point " << k;
            EXPECT_EQ(b, Spectrum(0.0)) << "point " << k;
        }
    }
    std::printf("[flat mirror] points: %d lit, %d outside the footprint, %d behind the "
                "occluder, %d skipped; lookups %llu tuples %llu paths %llu visible %llu\n",
                inside, dark, shadowed, skipped,
                static_cast<unsigned long long>(st.lookups),
                static_cast<unsigned long long>(st.tuples_solved),
                static_cast<unsigned long long>(st.paths_found),
                static_cast<unsigned long long>(st.paths_visible));
    EXPECT_GT(inside, 40);
    EXPECT_GT(dark, 40);
    EXPECT_GT(shadowed, 5);
    EXPECT_EQ(st.work_exceeded, 0u);
    // Outside the quad: 0 even with a table.
    SampleRng rng(1, 0, 0);
    EXPECT_EQ(en->caustic_irradiance(0, Vec3(2.5, 2.0, 0.0), rng, nullptr), Spectrum(0.0));
}

// radiance() on the same scene: a camera ray to a ceiling point x gets albedo / pi (direct
// + E(x)) with the caustic part in the AOV; one via the mirror to q gets F(cos) albedo /
// pi (direct(q) + E(q)) and no AOV (a specular vertex precedes the receiver).
TEST(IntegratorFlatMirror, RadianceAddsCausticsSeenDirectlyAndViaTheMirror) {
    testing::TempDir dir;
    auto ts = build_scene(k_mirror_scene, dir.path());
    ASSERT_TRUE(ts);
    IntegratorOptions opt;
    opt.mode = RenderMode::enumerate;
    auto in = Integrator::create(ts->scene, *ts->embree, ts->tables, opt);
    ASSERT_TRUE(in);
    const Vec3 albedo(0.5, 0.6, 0.7), down(0, -1, 0);
    // Direct light at ceiling point x (shadow ray crosses y = 1.5 halfway).
    auto direct = [&](const Vec3& x) {
        if (in_occluder(0.5 * (x + k_light)))
            return Spectrum(0.0);
        const Vec3 d = k_light - x;
        const double d2 = glm::dot(d, d);
        return albedo / M_PI * k_intensity * (std::fabs(glm::dot(d, down)) / std::sqrt(d2) / d2);
    };
    std::mt19937_64 gen(31);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int with_caustic = 0, via_mirror = 0;
    for (int k = 0; k < 300; ++k) {
        // A direction upward, tilted at most 45 degrees.
        const Vec3 w = glm::normalize(Vec3(u(gen), 1.0, u(gen)));
        SampleRng rng(1, static_cast<std::uint64_t>(k), 0);
        if (k % 2 == 0) {
            const Vec3 x(1.8 * u(gen), 2.0, 1.8 * u(gen));
            const Vec3 c = x - w * (0.9 / w.y);  // camera at y = 1.1, below the occluder
            const Expected e = mirror_closed_form(x);
            const Vec3 through = c + w * (0.4 / w.y);  // where the camera ray meets y = 1.5
            if (e.margin < 1e-6 || occluder_margin(0.5 * (x + k_light)) < 1e-6 ||
                in_occluder(through) || occluder_margin(through) < 1e-6)
                continue;
            const RadianceSample got = in->radiance(Ray{c, w}, rng, nullptr);
            expect_near_spectrum(got.caustic, albedo / M_PI * e.e, 1e-9, "AOV", k);
            expect_near_spectrum(got.total, direct(x) + albedo / M_PI * e.e, 1e-9, "total", k);
            with_caustic += e.e.x > 0.0;
        } else {
            const Vec3 m(0.45 * u(gen), 0.0, 0.45 * u(gen));
            const Vec3 c = m + w * (1.2 / w.y);
            const Vec3 r(-w.x, w.y, -w.z);  // the camera ray -w mirrored about y
            const Vec3 q = m + r * (2.0 / r.y), o = m + r * (1.5 / r.y);
            Spectrum want(0.0);
            const Expected e = mirror_closed_form(q);
            if (e.margin < 1e-6 || occluder_margin(o) < 1e-6 ||
                occluder_margin(0.5 * (q + k_light)) < 1e-6)
                continue;
            if (std::fabs(q.x) < 2.0 && std::fabs(q.z) < 2.0 && !in_occluder(o))
                want = fresnel_conductor(w.y, k_eta, k_k) * (direct(q) + albedo / M_PI * e.e);
            const RadianceSample got = in->radiance(Ray{c, -w}, rng, nullptr);
            expect_near_spectrum(got.total, want, 1e-9, "via mirror", k);
            EXPECT_EQ(got.caustic, Spectrum(0.0)) << "ray " << k;
            via_mirror += want.x > 0.0 && e.e.x > 0.0;
        }
    }
    EXPECT_GT(with_caustic, 30);
    EXPECT_GT(via_mirror, 30);
}

// Same (seed, stream, sample): bit-identical, also when the lazily built cell samplers
// are raced for by two threads on a fresh integrator, and without the sampler cache.
TEST(IntegratorDeterminism, SameCountersGiveBitIdenticalEstimates) {
    testing::TempDir dir;
    auto ts = build_scene(k_mirror_scene, dir.path());
    ASSERT_TRUE(ts);
    IntegratorOptions opt;
    opt.gamma.value = 2.0;  // many P < 1 (bounds are O(1) here)
    auto serial = Integrator::create(ts->scene, *ts->embree, ts->tables, opt);
    auto racing = Integrator::create(ts->scene, *ts->embree, ts->tables, opt);
    opt.cache_cell_samplers = false;
    auto uncached = Integrator::create(ts->scene, *ts->embree, ts->tables, opt);
    ASSERT_TRUE(serial && racing && uncached);
    constexpr int n = 600;
    std::vector<Vec3> points(n);
    std::mt19937_64 gen(7);
    std::uniform_real_distribution<double> u(-1.5, 1.5);
    for (Vec3& p : points)
        p = Vec3(u(gen), 2.0, u(gen));
    auto estimate = [&](const Integrator& in, int k, std::uint64_t sample) {
        SampleRng rng(42, static_cast<std::uint64_t>(k), sample);
        return in.caustic_irradiance(0, points[static_cast<std::size_t>(k)], rng, nullptr);
    };
    std::vector<Spectrum> a(n), b(n);
    for (int k = 0; k < n; ++k)
        a[static_cast<std::size_t>(k)] = estimate(*serial, k, 3);
    std::thread t1([&] {
        for (int k = 0; k < n; k += 2) b[static_cast<std::size_t>(k)] = estimate(*racing, k, 3);
    });
    std::thread t2([&] {
        for (int k = 1; k < n; k += 2) b[static_cast<std::size_t>(k)] = estimate(*racing, k, 3);
    });
    t1.join();
    t2.join();
    int differs_by_sample = 0;
    for (int k = 0; k < n; ++k) {
        const auto kk = static_cast<std::size_t>(k);
        EXPECT_EQ(a[kk], b[kk]) << "point " << k;
        EXPECT_EQ(a[kk], estimate(*serial, k, 3)) << "point " << k;
        EXPECT_EQ(a[kk], estimate(*uncached, k, 3)) << "point " << k;
        differs_by_sample += !(estimate(*serial, k, 4) == a[kk]);
    }
    // The estimate is random: another sample index changes some of them.
    EXPECT_GT(differs_by_sample, 10);
}

TEST(IntegratorCreate, RejectsTablesThatDoNotFitTheScene) {
    testing::TempDir dir;
    auto ts = build_scene(k_mirror_scene, dir.path());
    ASSERT_TRUE(ts);
    std::vector<table::Table> twice{ts->tables[0], ts->tables[0]};
    auto dup = Integrator::create(ts->scene, *ts->embree, twice, {});
    ASSERT_FALSE(dup);
    EXPECT_NE(dup.error().message.find("duplicates table 0"), std::string::npos)
        << dup.error().message;
    // Same table against a scene where object 0 is a dielectric and there is no receiver.
    auto glass = build_scene(R"({
      "format": "caustics-scene/1",
      "lights": [{"type": "point", "position": [0, 1, 0], "intensity": [1, 1, 1]}],
      "materials": {"glass": {"type": "dielectric", "ior": 1.5}},
      "objects": [{"quad": {"origin": [-1, 0, -1], "edge_u": [0, 0, 2],
                            "edge_v": [2, 0, 0]}, "material": "glass"}]
    })", dir.path(), false);
    ASSERT_TRUE(glass);
    auto wrong = Integrator::create(glass->scene, *glass->embree, ts->tables, {});
    ASSERT_FALSE(wrong);
    EXPECT_EQ(wrong.error().code, ErrorCode::invalid_argument);
    EXPECT_NE(wrong.error().message.find("table 0 (R, light 0, receiver 0)"),
              std::string::npos)
        << wrong.error().message;
    IntegratorOptions bad;
    bad.gamma.value = -1.0;
    EXPECT_FALSE(Integrator::create(ts->scene, *ts->embree, ts->tables, bad));
}

}  // namespace
}  // namespace caustics::render
