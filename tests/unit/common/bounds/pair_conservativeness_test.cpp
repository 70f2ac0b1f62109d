// SPDX-License-Identifier: Apache-2.0
// Conservativeness of bound_pair (two-bounce chains) against forward-traced paths
// (tests/support/two_vertex_oracle.h, plain double ray geometry): on random
// path-carrying pairs of the shared meshes (TT through one closed glass mesh) and of
// scenes built here (RR: two facing curved mirrors; RT, TR: a curved mirror and a curved
// glass sheet), every admissible path must find an entry of its pair at its cell with
// bound >= its finite-difference irradiance. Zero violations; each case also asserts how
// much it checked, so that it cannot pass vacuously.
#include <gtest/gtest.h>

#include <filesystem>

#include "common/scene/obj_loader.h"
#include "tests/support/procedural_meshes.h"
#include "tests/unit/common/bounds/pair_check.h"

namespace caustics::bounds::pair_test {
namespace {

const std::filesystem::path k_meshes = CAUSTICS_TEST_MESHES;

geometry::Receiver quad(const Vec3& o, const Vec3& eu, const Vec3& ev) {
    return geometry::Receiver{o, eu, ev};
}

BoundParams cheap() {
    BoundParams p;
    p.min_box = 1e-3;
    return p;
}

ct::TwoVertexSetup setup(const Vec3& light, const geometry::Receiver& rc, ct::SpecularEvent e1,
                         ct::SpecularEvent e2, double ior1 = 1.5, double ior2 = 1.5) {
    ct::TwoVertexSetup s;
    s.light = light;
    s.receiver = rc;
    s.first.event = e1;
    s.second.event = e2;
    s.first.ior = ior1;
    s.second.ior = ior2;
    return s;
}

constexpr auto k_t = ct::SpecularEvent::refraction;
constexpr auto k_r = ct::SpecularEvent::reflection;

// TT through one closed glass mesh of tests/data/meshes.
PairOutcome run_glass_mesh(const std::string& label, const std::string& file, const Vec3& light,
                           const geometry::Receiver& rc, double ior, std::size_t pairs,
                           std::uint64_t seed) {
    auto mesh = scene::load_obj(k_meshes / file);
    EXPECT_TRUE(mesh.has_value()) << file;
    if (!mesh)
        return {};
    PairCase c;
    c.label = label;
    c.first = *mesh;
    c.second = *mesh;
    c.chain = scene::Chain::TT;
    c.setup = setup(light, rc, k_t, k_t, ior, ior);
    c.params = cheap();
    c.pairs = pairs;
    c.seed = seed;
    const auto found = find_pairs(c);
    EXPECT_GE(found.size(), pairs / 2) << label << ": too few path-carrying pairs found";
    return check_pairs(c, found);
}

const geometry::Receiver k_sphere_floor =
    quad(Vec3(-6, -1.5, -6), Vec3(12, 0, 0), Vec3(0, 0, 12));

TEST(PairConservativeness, SlabGlassTT) {
    const PairOutcome o =
        run_glass_mesh("slab TT 1.5", "slab.obj", Vec3(1, 2, -2),
                       quad(Vec3(-4, -0.25, -4), Vec3(8, 0, 0), Vec3(0, 0, 8)), 1.5, 40, 31);
    EXPECT_GE(o.checked, 20000u);
}

TEST(PairConservativeness, Ball80GlassTT) {
    const PairOutcome o = run_glass_mesh("ball80 TT 1.5", "ball80.obj", Vec3(1.5, 3, -1),
                                         k_sphere_floor, 1.5, 40, 32);
    EXPECT_GE(o.checked, 20000u);
}

TEST(PairConservativeness, Ball320GlassTT) {
    const PairOutcome o = run_glass_mesh("ball320 TT 1.5", "ball320.obj", Vec3(1.5, 3, -1),
                                         k_sphere_floor, 1.5, 40, 33);
    EXPECT_GE(o.checked, 20000u);
}

TEST(PairConservativeness, StdsphereGlassTT) {
    const PairOutcome o = run_glass_mesh("stdsphere TT 1.5", "stdsphere.obj", Vec3(1.5, 3, -1),
                                         k_sphere_floor, 1.5, 40, 34);
    EXPECT_GE(o.checked, 20000u);
}

TEST(PairConservativeness, Bunny200GlassTT) {
    const PairOutcome o =
        run_glass_mesh("bunny200 TT 1.33", "bunny200.obj", Vec3(0.4, 3, 0.3),
                       quad(Vec3(-6, -0.3, -6), Vec3(12, 0, 0), Vec3(0, 0, 12)), 1.33, 40, 35);
    EXPECT_GE(o.checked, 20000u);
}

// A curved mirror (normals +y) at y = 0 and a second one at y = 2 facing down.
geometry::Mesh lower_mirror() { return ct::wavy_sheet(3, 0.08, 1.0, Vec3(0.0), 1.0); }
geometry::Mesh upper_sheet() {
    geometry::Mesh m = ct::wavy_sheet(4, 0.1, 2.5, Vec3(1.0, 2.0, 0.0), 0.7);
    ct::flip_normals(m);
    ct::reverse_winding(m);
    return m;
}

PairOutcome run_two_sheets(const std::string& label, scene::Chain chain,
                           const geometry::Mesh& first, const geometry::Mesh& second,
                           const Vec3& light, const geometry::Receiver& rc,
                           ct::SpecularEvent e1, ct::SpecularEvent e2, std::uint64_t seed) {
    PairCase c;
    c.label = label;
    c.first = first;
    c.second = second;
    c.same_mesh = false;
    c.chain = chain;
    c.setup = setup(light, rc, e1, e2, 1.5, 1.5);
    c.params = cheap();
    c.pairs = 40;
    c.samples_per_pair = 6000;
    c.seed = seed;
    const auto found = find_pairs(c);
    EXPECT_GE(found.size(), 20u) << label << ": too few path-carrying pairs found";
    return check_pairs(c, found);
}

TEST(PairConservativeness, FacingMirrorsRR) {
    const PairOutcome o =
        run_two_sheets("facing mirrors RR", scene::Chain::RR, lower_mirror(), upper_sheet(),
                       Vec3(-0.8, 0.8, 0.2),
                       quad(Vec3(-6, -0.5, -6), Vec3(12, 0, 0), Vec3(0, 0, 12)), k_r, k_r, 41);
    EXPECT_GE(o.checked, 20000u);
}

// Light -> mirror (y = 0) -> glass sheet above, entered from below -> ceiling.
TEST(PairConservativeness, MirrorThenGlassRT) {
    const PairOutcome o =
        run_two_sheets("mirror+glass RT", scene::Chain::RT, lower_mirror(), upper_sheet(),
                       Vec3(-0.8, 0.8, 0.2),
                       quad(Vec3(-6, 3.5, -6), Vec3(12, 0, 0), Vec3(0, 0, 12)), k_r, k_t, 42);
    EXPECT_GE(o.checked, 20000u);
}

// Light above -> glass sheet (y = 2, entered from above) -> mirror (y = 0) -> plane y = 1.
TEST(PairConservativeness, GlassThenMirrorTR) {
    geometry::Mesh glass = ct::wavy_sheet(4, 0.1, 2.0, Vec3(0.0, 2.0, 0.0), 0.7);
    const PairOutcome o = run_two_sheets(
        "glass+mirror TR", scene::Chain::TR, glass, lower_mirror(), Vec3(0.3, 4.0, 0.2),
        quad(Vec3(-6, 1.0, -6), Vec3(12, 0, 0), Vec3(0, 0, 12)), k_t, k_r, 43);
    EXPECT_GE(o.checked, 15000u);
}

}  // namespace
}  // namespace caustics::bounds::pair_test
