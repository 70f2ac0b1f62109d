// SPDX-License-Identifier: Apache-2.0
// Conservativeness of bound_triangle on every test mesh (tests/data/meshes): seeded random
// admissible paths (brute-force oracle, tests/support) must find an entry of their triangle
// at their cell with bound >= E (up to the oracle's finite-difference error estimate).
// Zero violations.
//
// So that a case cannot pass vacuously, each also asserts how much it checked and how
// tight its bounds are (Limits): at least `min_checked` paths checked (admissible, with a
// reliable FD estimate and an entry at their cell), at most a fraction `max_unbounded` of
// those checks on an unbounded entry (k_unbounded: no finite bound), and a median bound / E
// of at most `max_median` over the finite ones. Measured on the code of issue 15 (sampler
// and bounder are deterministic, so the values are exact for that code; the limits leave
// room for changes of the bounder, not for noise):
//
//                                  measured (issue 15)           |        limits
//   case                     checked  on unbounded   median   p99 | checked  unbnd median
//   plane_low R                98952   5933 (6.0 %)   1.28  19.7 |   90000   10 %    2.0
//   plane R                    94155   1140 (1.2 %)   1.22  4.38 |   85000    3 %    2.0
//   plane1k R (res 512)        75079   3156 (4.2 %)   1.42  21.2 |   67000    7 %    2.0
//   plane7k R                  79920   1801 (2.3 %)   1.36  9.27 |   72000    4 %    2.0
//   slab T 1.5                 52816   3123 (5.9 %)   1.21  15.5 |   47000   10 %    2.0
//   ball80 T 1.5               55828  33632 (60.2 %)  3.19   181 |   50000   70 %    5.0
//   ball80 R                   55418      0 (0 %)     1.41  3.19 |   50000    1 %    2.0
//   ball320 T 1.5              53075  22704 (42.8 %)  2.10   104 |   47000   55 %    3.5
//   ball320 R                  46679      0 (0 %)     1.37  2.71 |   42000    1 %    2.0
//   stdsphere T 1.5            68579   7113 (10.4 %)  1.16    44 |   61000   15 %    2.0
//   pool4k T 1.33             100000   3224 (3.2 %)   1.07  9.96 |   90000    6 %    1.6
//   pool4k T 1.33 flipped uv  100000   3224 (3.2 %)   1.07  9.96 |   90000    6 %    1.6
//   bunny200 R                 37756    857 (2.3 %)   1.53  27.8 |   34000    4 %    2.5
//
// Every run prints its own values (the "[bounds]" line) next to its limits.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include "common/bounds/bound_params.h"
#include "common/bounds/triangle_bounder.h"
#include "common/geometry/mesh.h"
#include "common/geometry/receiver.h"
#include "common/scene/obj_loader.h"
#include "common/util/parallel.h"
#include "tests/support/forward_oracle.h"
#include "tests/support/path_sampler.h"

namespace caustics::bounds {
namespace {

namespace ct = caustics::testing;

const std::filesystem::path k_meshes = CAUSTICS_TEST_MESHES;

SpecularTriangle to_bounder(const ct::SpecularTriangle& t) {
    return SpecularTriangle{t.p[0], t.p[1] - t.p[0], t.p[2] - t.p[0],
                            t.n[0], t.n[1] - t.n[0], t.n[2] - t.n[0]};
}

using CellMap = std::unordered_map<long, double>;  // key j * res + i

struct MeshCase {
    std::string label;
    std::string file;
    scene::Chain chain = scene::Chain::R;
    double ior = 1.5;
    Vec3 light{0.0};
    geometry::Receiver receiver;
    int res = 128;
    BoundParams params;
    std::size_t subset = 0;    // bound only this many seeded random triangles (0: all)
    std::size_t samples = 0;   // sample_paths draws (over the subset)
    std::uint64_t seed = 1;
};

// What a case must reach (see the table at the top).
struct Limits {
    std::size_t min_checked = 1;   // paths whose bound was compared with E
    double max_unbounded = 0.0;    // fraction of those checks on a k_unbounded entry
    double max_median = 1.0;       // median bound / E over the finite checks
};

BoundParams scene_defaults() {
    BoundParams p;  // alpha 2, sigma 1e-4, min_box 1e-4, tolerance 0.5
    return p;
}

BoundParams cheap() {
    BoundParams p;
    p.min_box = 1e-3;
    return p;
}

struct Outcome {
    std::size_t triangles = 0, drawn = 0, admissible = 0, unreliable = 0;
    std::size_t checked = 0, violations = 0, missing = 0, on_unbounded = 0;
    std::size_t bad_values = 0;  // NaN, +inf, negative
    long nodes = 0, max_nodes = 0;
    double median = 0, p99 = 0, seconds = 0;
};

double quantile(std::vector<double> v, double q) {
    if (v.empty())
        return 0.0;
    const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[k];
}

Outcome run_case(const MeshCase& mc, const Limits& limits) {
    const auto t0 = std::chrono::steady_clock::now();
    Outcome out;
    auto mesh = scene::load_obj(k_meshes / mc.file);
    if (!mesh) {
        ADD_FAILURE() << mc.label << ": the vendored test mesh " << (k_meshes / mc.file)
                      << " (tests/data/meshes) is missing or does not load: "
                      << mesh.error().message;
        return out;
    }
    std::vector<ct::TriangleRef> refs = ct::triangle_refs(*mesh, 0);
    if (mc.subset > 0 && mc.subset < refs.size()) {
        std::mt19937_64 rng(mc.seed * 7919 + 17);
        for (std::size_t k = 0; k < mc.subset; ++k) {  // partial Fisher-Yates
            const std::size_t r = k + static_cast<std::size_t>(rng() % (refs.size() - k));
            std::swap(refs[k], refs[r]);
        }
        refs.resize(mc.subset);
    }
    out.triangles = refs.size();
    ct::OracleSetup setup;
    setup.light = mc.light;
    setup.receiver = mc.receiver;
    setup.res = mc.res;
    setup.event = mc.chain == scene::Chain::R ? ct::SpecularEvent::reflection
                                              : ct::SpecularEvent::refraction;
    setup.ior = mc.ior;
    ct::SampleStats ss;
    const std::vector<ct::PathSample> samples =
        ct::sample_paths(refs, setup, mc.samples, mc.seed, {}, &ss);
    out.drawn = ss.drawn;
    out.admissible = ss.admissible;
    out.unreliable = ss.unreliable;

    // Bound every triangle of the subset that received a sample (others are not checked).
    std::map<int, std::size_t> index;  // triangle id -> position in refs
    for (std::size_t k = 0; k < refs.size(); ++k)
        index[refs[k].triangle] = k;
    std::vector<char> needed(refs.size(), 0);
    for (const auto& s : samples)
        needed[index[s.triangle]] = 1;
    std::vector<std::size_t> todo;
    for (std::size_t k = 0; k < refs.size(); ++k)
        if (needed[k])
            todo.push_back(k);
    std::vector<CellMap> maps(refs.size());
    std::vector<long> nodes(refs.size(), 0);
    std::vector<std::size_t> bad(refs.size(), 0);
    parallel_for(todo.size(), 2, [&](std::size_t item, int) {
        const std::size_t k = todo[item];
        TriangleJob job;
        job.triangle = to_bounder(refs[k].tri);
        job.chain = mc.chain;
        job.ior = mc.ior;
        TriangleStats st;
        const auto cells = bound_triangle(job, mc.light, mc.receiver, mc.res, mc.params, &st);
        nodes[k] = st.nodes;
        for (const CellBound& c : cells) {
            if (!(c.bound >= 0.0) || !(c.bound <= k_unbounded) || c.i < 0 || c.j < 0 ||
                c.i >= mc.res || c.j >= mc.res)
                ++bad[k];
            maps[k][static_cast<long>(c.j) * mc.res + c.i] = c.bound;
        }
    });
    for (std::size_t k = 0; k < refs.size(); ++k) {
        out.nodes += nodes[k];
        out.max_nodes = std::max(out.max_nodes, nodes[k]);
        out.bad_values += bad[k];
    }

    std::vector<double> ratios;
    int printed = 0;
    for (const auto& s : samples) {
        const CellMap& m = maps[index[s.triangle]];
        const auto it = m.find(static_cast<long>(s.cell.j) * mc.res + s.cell.i);
        const double e = s.irradiance.value;
        const bool missing = it == m.end();
        // An admissible path needs an entry at its cell whatever its E (position bound).
        // Its E is checked only where the FD estimate is reliable.
        bool violated = missing;
        if (!missing && s.irradiance.reliable) {
            ++out.checked;
            if (it->second >= k_unbounded)
                ++out.on_unbounded;
            else if (e > 0.0)
                ratios.push_back(it->second / e);
            violated = e - s.irradiance.error > it->second;
        }
        if (missing)
            ++out.missing;
        if (violated) {
            ++out.violations;
            if (printed++ < 20)
                ADD_FAILURE() << mc.label << ": triangle " << s.triangle << " (u,v)=("
                              << s.u << "," << s.v << ") (u2,v2)=(" << s.u2 << "," << s.v2
                              << ") cell (" << s.cell.i << "," << s.cell.j << ") E=" << e
                              << " +- " << s.irradiance.error
                              << (s.irradiance.reliable ? "" : " (unreliable)")
                              << " bound="
                              << (missing ? std::string("MISSING")
                                          : std::to_string(it->second));
        }
    }
    const std::size_t finite = ratios.size();
    out.median = quantile(ratios, 0.5);
    out.p99 = quantile(ratios, 0.99);
    out.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf(
        "[bounds] %-26s res %4d min_box %.0e tris %5zu drawn %7zu admissible %7zu "
        "unreliable %5zu checked %7zu violations %zu (missing %zu) on_unbounded %zu "
        "bound/E median %.3g p99 %.3g nodes %ld (max/tri %ld) %.1f s\n",
        mc.label.c_str(), mc.res, mc.params.min_box, out.triangles, out.drawn,
        out.admissible, out.unreliable, out.checked, out.violations, out.missing,
        out.on_unbounded, out.median, out.p99, out.nodes, out.max_nodes, out.seconds);
    const double unbounded_fraction =
        out.checked == 0 ? 1.0
                         : static_cast<double>(out.on_unbounded) / static_cast<double>(out.checked);
    std::printf("[bounds] %-26s limits: checked %zu >= %zu, on_unbounded %.2f %% <= %.0f %%, "
                "median %.3g <= %.3g\n",
                mc.label.c_str(), out.checked, limits.min_checked, 100.0 * unbounded_fraction,
                100.0 * limits.max_unbounded, out.median, limits.max_median);
    std::fflush(stdout);
    EXPECT_EQ(out.violations, 0u) << mc.label;
    EXPECT_EQ(out.bad_values, 0u) << mc.label << ": NaN, negative or +inf bounds";
    EXPECT_GE(out.checked, limits.min_checked)
        << mc.label << ": too few admissible paths checked (" << out.admissible
        << " admissible of " << out.drawn << " drawn, " << out.unreliable << " unreliable, "
        << out.missing << " missing)";
    EXPECT_LE(unbounded_fraction, limits.max_unbounded)
        << mc.label << ": " << out.on_unbounded << " of " << out.checked
        << " checks landed on unbounded entries";
    EXPECT_GT(finite, 0u) << mc.label << ": no check landed on a finite bound";
    EXPECT_LE(out.median, limits.max_median)
        << mc.label << ": the median bound / E over " << finite
        << " finite checks is too loose";
    return out;
}

geometry::Receiver quad(const Vec3& o, const Vec3& eu, const Vec3& ev) {
    return geometry::Receiver{o, eu, ev};
}

// The paper's Plane setup (CONTRACT/README): light (3, 1, 4), floor receiver.
const geometry::Receiver k_plane_floor = quad(Vec3(-3, 0, 3), Vec3(6, 0, 0), Vec3(0, 0, -6));
// The paper's Pool setup and the same quad with the (u, v) orientation flipped.
const geometry::Receiver k_pool_bottom =
    quad(Vec3(-8, -2, -8), Vec3(16, 0, 0), Vec3(0, 0, 16));
const geometry::Receiver k_pool_bottom_flipped =
    quad(Vec3(-8, -2, 8), Vec3(0, 0, -16), Vec3(16, 0, 0));
// Sheets in z ~ 0 facing +z: light in front, receiver further out in front.
const geometry::Receiver k_front_wall = quad(Vec3(-6, -6, 3), Vec3(12, 0, 0), Vec3(0, 12, 0));
// A floor below the unit spheres.
const geometry::Receiver k_sphere_floor =
    quad(Vec3(-6, -1.5, -6), Vec3(12, 0, 0), Vec3(0, 0, 12));

MeshCase make(std::string label, std::string file, scene::Chain chain, double ior, Vec3 light,
              geometry::Receiver rc, int res, BoundParams params, std::size_t subset,
              std::size_t samples, std::uint64_t seed) {
    MeshCase m;
    m.label = std::move(label);
    m.file = std::move(file);
    m.chain = chain;
    m.ior = ior;
    m.light = light;
    m.receiver = rc;
    m.res = res;
    m.params = params;
    m.subset = subset;
    m.samples = samples;
    m.seed = seed;
    return m;
}

using scene::Chain;

TEST(MeshConservativeness, PlaneLow) {
    run_case(make("plane_low R", "plane_low.obj", Chain::R, 1.5, Vec3(0.3, -0.5, 1.5),
                  k_front_wall, 512, scene_defaults(), 0, 100000, 11),
             Limits{90000, 0.10, 2.0});
}

TEST(MeshConservativeness, Plane) {
    run_case(make("plane R", "plane.obj", Chain::R, 1.5, Vec3(0.3, 0.2, 1.5), k_front_wall,
                  512, scene_defaults(), 0, 100000, 12),
             Limits{85000, 0.03, 2.0});
}

TEST(MeshConservativeness, Plane1kSceneDefaults) {
    run_case(make("plane1k R (res 512)", "plane1k.obj", Chain::R, 1.5, Vec3(3, 1, 4),
                  k_plane_floor, 512, scene_defaults(), 300, 150000, 13),
             Limits{67000, 0.07, 2.0});
}

TEST(MeshConservativeness, Plane7k) {
    run_case(make("plane7k R", "plane7k.obj", Chain::R, 1.5, Vec3(3, 1, 4), k_plane_floor,
                  128, cheap(), 600, 150000, 14),
             Limits{72000, 0.04, 2.0});
}

TEST(MeshConservativeness, SlabGlass) {
    run_case(make("slab T 1.5", "slab.obj", Chain::T, 1.5, Vec3(1, 2, -2),
                  quad(Vec3(-4, -0.25, -4), Vec3(8, 0, 0), Vec3(0, 0, 8)), 128, cheap(), 120,
                  100000, 15),
             Limits{47000, 0.10, 2.0});
}

TEST(MeshConservativeness, Ball80Glass) {
    run_case(make("ball80 T 1.5", "ball80.obj", Chain::T, 1.5, Vec3(1.5, 3, -1),
                  k_sphere_floor, 128, cheap(), 0, 100000, 16),
             Limits{50000, 0.70, 5.0});
}

TEST(MeshConservativeness, Ball80Mirror) {
    run_case(make("ball80 R", "ball80.obj", Chain::R, 1.5, Vec3(3, 1, -1), k_sphere_floor, 128,
                  cheap(), 0, 400000, 17),
             Limits{50000, 0.01, 2.0});
}

TEST(MeshConservativeness, Ball320Glass) {
    run_case(make("ball320 T 1.5", "ball320.obj", Chain::T, 1.5, Vec3(1.5, 3, -1),
                  k_sphere_floor, 128, cheap(), 100, 100000, 18),
             Limits{47000, 0.55, 3.5});
}

TEST(MeshConservativeness, Ball320Mirror) {
    run_case(make("ball320 R", "ball320.obj", Chain::R, 1.5, Vec3(3, 1, -1), k_sphere_floor,
                  128, cheap(), 120, 400000, 19),
             Limits{42000, 0.01, 2.0});
}

TEST(MeshConservativeness, StdsphereGlass) {
    run_case(make("stdsphere T 1.5", "stdsphere.obj", Chain::T, 1.5, Vec3(1.5, 3, -1),
                  k_sphere_floor, 128, cheap(), 100, 100000, 20),
             Limits{61000, 0.15, 2.0});
}

TEST(MeshConservativeness, Pool4kWater) {
    run_case(make("pool4k T 1.33", "pool4k.obj", Chain::T, 1.33, Vec3(-2, 3, 4),
                  k_pool_bottom, 128, cheap(), 200, 100000, 21),
             Limits{90000, 0.06, 1.6});
}

// The bounder has no facing test: the same pool with the receiver's (u, v) axes swapped
// (normal now -y, away from the light) must be covered just as well.
TEST(MeshConservativeness, Pool4kWaterFlippedReceiver) {
    run_case(make("pool4k T 1.33 flipped uv", "pool4k.obj", Chain::T, 1.33, Vec3(-2, 3, 4),
                  k_pool_bottom_flipped, 128, cheap(), 200, 100000, 21),
             Limits{90000, 0.06, 1.6});
}

TEST(MeshConservativeness, Bunny200Mirror) {
    run_case(make("bunny200 R", "bunny200.obj", Chain::R, 1.5, Vec3(2, 1.5, 1),
                  quad(Vec3(-2.5, -1, 3), Vec3(0, 0, -6), Vec3(0, 4, 0)), 128, cheap(), 0,
                  400000, 22),
             Limits{34000, 0.04, 2.5});
}

}  // namespace
}  // namespace caustics::bounds
