// SPDX-License-Identifier: Apache-2.0
// The light tracer on TT chains (issue 12) against closed forms computed without the
// renderer: a plane-parallel glass plate (lateral shift, (1 - F) at both faces, the
// ray-transfer Jacobian), total internal reflection at the second vertex (a prism), and
// the two-bounce example scenes (their chains, photons through them, the slab's normals).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "client/render/light_tracer.h"
#include "common/scene/effects.h"
#include "tests/unit/client/render/render_test_scenes.h"
#include "tests/unit/client/render/two_bounce_lt_util.h"

namespace caustics::render {
namespace {

using testing_scenes::CellStats;
using testing_scenes::load_scene_text;
using testing_scenes::trace_cells;
using two_bounce_testing::g17;
using two_bounce_testing::landed;
using two_bounce_testing::ScratchDir;

// Writes a closed box [lo, hi] (12 triangles, counter-clockwise seen from outside, one
// outward face normal per face) as an OBJ file.
void write_box_obj(const std::filesystem::path& file, const Vec3& lo, const Vec3& hi) {
    std::ofstream out(file);
    for (int k = 0; k < 8; ++k)
        out << "v " << g17((k & 1) ? hi.x : lo.x) << " " << g17((k & 2) ? hi.y : lo.y) << " "
            << g17((k & 4) ? hi.z : lo.z) << "\n";
    out << "vn -1 0 0\nvn 1 0 0\nvn 0 -1 0\nvn 0 1 0\nvn 0 0 -1\nvn 0 0 1\n";
    // Faces as corner quads (a, b, c, d) counter-clockwise from outside, with normal n.
    const int faces[6][5] = {{1, 5, 7, 3, 1}, {2, 4, 8, 6, 2}, {1, 2, 6, 5, 3},
                             {3, 7, 8, 4, 4}, {1, 3, 4, 2, 5}, {5, 6, 8, 7, 6}};
    for (const auto& f : faces) {
        const int n = f[4];
        out << "f " << f[0] << "//" << n << " " << f[1] << "//" << n << " " << f[2] << "//" << n
            << "\n";
        out << "f " << f[0] << "//" << n << " " << f[2] << "//" << n << " " << f[3] << "//" << n
            << "\n";
    }
}

TEST(LightTracerTwoBounce, GlassPlateTTMatchesTheParallelPlateClosedForm) {
    // A closed glass box x, z in [-3, 3], y in [1, 1.3] (n = 1.5), the light h1 = 0.7 above
    // it, the floor h2 = 1 below it. A ray at angle theta from the vertical refracts to
    // theta_t (sin theta = n sin theta_t), crosses the plate and leaves parallel to its
    // incident direction, shifted, landing at radius
    //   rho(theta) = (h1 + h2) tan(theta) + t tan(theta_t)
    // from the light's foot. Flux conservation I dw (1 - F_in)(1 - F_out) = E dA with
    // dw = sin(theta) dtheta dphi and dA = rho drho dphi gives
    //   E(rho) = (1 - F_in)(1 - F_out) I sin(theta) / (rho drho/dtheta),
    //   drho/dtheta = (h1 + h2) / cos^2(theta) + t cos(theta) / (n cos^3(theta_t)),
    // F_in = F(cos theta, n), F_out = F(cos theta_t, 1 / n) (equal, but both computed).
    ScratchDir dir;
    write_box_obj(dir.path / "plate.obj", Vec3(-3, 1, -3), Vec3(3, 1.3, 3));
    const scene::Scene sc = load_scene_text(R"({
  "format": "caustics-scene/1",
  "lights": [{"type": "point", "position": [0.2, 2.0, -0.1], "intensity": [7, 6, 5]}],
  "materials": {
    "glass": {"type": "dielectric", "ior": 1.5},
    "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"mesh": "plate.obj", "material": "glass"},
    {"quad": {"origin": [-1, 0, 1], "edge_u": [2, 0, 0], "edge_v": [0, 0, -2]},
     "material": "floor", "receiver": true}
  ],
  "caustics": {"effects": "auto", "grid_resolution": 8}
})",
                                            dir.path.string());
    ASSERT_EQ(sc.effects.chains, (std::vector<scene::Chain>{scene::Chain::T, scene::Chain::TT}))
        << scene::describe(sc.effects);
    const std::vector<CoveredChain> covered = covered_chains(sc);
    ASSERT_EQ(covered.size(), 2u);
    EXPECT_EQ(covered[1].chain, scene::Chain::TT);
    auto embree = EmbreeScene::build(sc);
    ASSERT_TRUE(embree) << embree.error().message;
    auto lt = LightTracer::create(sc, *embree, covered);
    ASSERT_TRUE(lt) << lt.error().message;
    const CellStats cells = trace_cells(*lt, sc, 6'000'000, 22);
    const double h = 1.7, t = 0.3, n = 1.5;
    const auto rho_of = [&](double ti) {
        return h * std::tan(ti) + t * std::tan(std::asin(std::sin(ti) / n));
    };
    const auto irradiance = [&](const Vec3& x) {
        const double rho = std::hypot(x.x - 0.2, x.z + 0.1);
        double lo = 0.0, hi = 0.5 * std::numbers::pi - 1e-9;  // rho is increasing
        for (int it = 0; it < 200; ++it) {
            const double mid = 0.5 * (lo + hi);
            (rho_of(mid) < rho ? lo : hi) = mid;
        }
        const double ti = 0.5 * (lo + hi), tt = std::asin(std::sin(ti) / n);
        const double ci = std::cos(ti), ct = std::cos(tt);
        const double drho = h / (ci * ci) + t * ci / (n * ct * ct * ct);
        const double f_in = fresnel_dielectric(ci, n), f_out = fresnel_dielectric(ct, 1.0 / n);
        return Vec3(7, 6, 5) * ((1.0 - f_in) * (1.0 - f_out) * std::sin(ti) / (rho * drho));
    };
    testing_scenes::expect_cells_match(cells, sc.receivers[0].quad, irradiance);
}

TEST(LightTracerTwoBounce, TotalInternalReflectionAtTheSecondVertexCarriesNothing) {
    // A right prism (legs on x = 0 and y = 0, hypotenuse x + y = 1, z in [-1, 1]) lit
    // through its x = 0 face from (-6, 0.5, 0): inside, the rays meet the hypotenuse at
    // about 45 degrees (within 9). With n = 1.8 (critical angle 33.7 degrees) every one is
    // totally reflected there: no TT photon reaches the wall x = 2 behind the hypotenuse.
    // With n = 1.2 (critical 56.4 degrees) they all leave through it.
    ScratchDir dir;
    {
        std::ofstream out(dir.path / "prism.obj");
        out << "v 0 0 -1\nv 1 0 -1\nv 0 1 -1\nv 0 0 1\nv 1 0 1\nv 0 1 1\n";
        out << "vn 0 0 -1\nvn 0 0 1\nvn 0 -1 0\nvn -1 0 0\nvn 0.7071067811865476 "
               "0.7071067811865476 0\n";
        out << "f 1//1 3//1 2//1\nf 4//2 5//2 6//2\n"   // z = -1, z = 1
            << "f 1//3 2//3 5//3\nf 1//3 5//3 4//3\n"   // y = 0
            << "f 1//4 4//4 6//4\nf 1//4 6//4 3//4\n"   // x = 0
            << "f 2//5 3//5 6//5\nf 2//5 6//5 5//5\n";  // hypotenuse
    }
    const auto scene_with_ior = [&](const char* ior) {
        return load_scene_text(std::string(R"({
  "format": "caustics-scene/1",
  "lights": [{"type": "point", "position": [-6, 0.5, 0], "intensity": [1, 1, 1]}],
  "materials": {
    "glass": {"type": "dielectric", "ior": )") +
                                   ior + R"(},
    "wall": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    {"mesh": "prism.obj", "material": "glass"},
    {"quad": {"origin": [2, -3, -3], "edge_u": [0, 0, 6], "edge_v": [0, 6, 0]},
     "material": "wall", "receiver": true}
  ],
  "caustics": {"effects": "auto", "grid_resolution": 4}
})",
                               dir.path.string());
    };
    const scene::Scene dense = scene_with_ior("1.8"), light = scene_with_ior("1.2");
    ASSERT_TRUE(dense.effects.contains(scene::Chain::TT)) << scene::describe(dense.effects);
    EXPECT_EQ(landed(dense, scene::Chain::TT, 200'000, 5), 0u);
    EXPECT_GT(landed(light, scene::Chain::TT, 200'000, 5), 10'000u);
}

// The two-bounce example scenes (examples/slab, examples/mirrors): the effect analysis
// lists their chain, the light tracer lands photons through it, and the slab's two
// sheets have shading normals pointing out of the glass (each sheet's mean normal points
// away from the other sheet), so light enters one and leaves the other.
TEST(LightTracerTwoBounce, ExampleScenesCoverTheirTwoBounceChains) {
    const std::filesystem::path examples =
        std::filesystem::path(CAUSTICS_SOURCE_DIR) / "examples";
    struct Case {
        const char* scene;
        std::vector<scene::Chain> chains;
        scene::Chain two_bounce;
    };
    for (const Case& c :
         {Case{"slab/scene.json", {scene::Chain::T, scene::Chain::TT}, scene::Chain::TT},
          Case{"mirrors/scene.json", {scene::Chain::R, scene::Chain::RR}, scene::Chain::RR}}) {
        auto sc = scene::load_scene(examples / c.scene);
        ASSERT_TRUE(sc) << sc.error().message;
        EXPECT_EQ(sc->effects.chains, c.chains) << scene::describe(sc->effects);
        EXPECT_GT(landed(*sc, c.two_bounce, 200'000, 7), 1000u) << c.scene;
    }
    auto slab = scene::load_scene(examples / "slab/scene.json");
    ASSERT_TRUE(slab) << slab.error().message;
    const std::vector<geometry::Mesh> sheets = scene::connected_components(slab->mesh_of(0));
    ASSERT_EQ(sheets.size(), 2u);
    const auto centroid = [](const geometry::Mesh& m) {
        Vec3 sum(0.0);
        for (std::size_t t = 0; t < m.triangle_count(); ++t)
            sum += m.triangle(t).p0;
        return sum / static_cast<double>(m.triangle_count());
    };
    for (int k = 0; k < 2; ++k) {
        const geometry::Mesh& sheet = sheets[static_cast<std::size_t>(k)];
        const Vec3 away = centroid(sheet) - centroid(sheets[static_cast<std::size_t>(1 - k)]);
        std::size_t outward = 0;
        for (std::size_t t = 0; t < sheet.triangle_count(); ++t)
            outward += glm::dot(sheet.normal(t, 0) + sheet.normal(t, 1) + sheet.normal(t, 2),
                                away) > 0.0;
        EXPECT_EQ(outward, sheet.triangle_count()) << "sheet " << k;
    }
}

}  // namespace
}  // namespace caustics::render
