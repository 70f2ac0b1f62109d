// SPDX-License-Identifier: Apache-2.0
// The light tracer on two-bounce chains (issue 12) against closed forms computed without
// the renderer: a gold + silver periscope (RR: the twice-mirrored light, Fresnel per
// mirror and channel), a plane-parallel glass plate (TT: lateral shift, (1 - F) at both
// faces, the ray-transfer Jacobian), and the vertex rules of CONTRACT.md "Admissible
// vertex" at the second vertex (a mirror seen from behind, total internal reflection)
// and on the segment between the vertices (a blocker).
#include <gtest/gtest.h>

#include <stdlib.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "client/render/light_tracer.h"
#include "common/scene/effects.h"
#include "tests/unit/client/render/render_test_scenes.h"

namespace caustics::render {
namespace {

using testing_scenes::CellStats;
using testing_scenes::load_scene_text;
using testing_scenes::trace_cells;

// Returns the entries of `covered` with chain `chain`.
std::vector<CoveredChain> chains_of(const std::vector<CoveredChain>& covered,
                                    scene::Chain chain) {
    std::vector<CoveredChain> out;
    for (const CoveredChain& c : covered)
        if (c.chain == chain)
            out.push_back(c);
    return out;
}

std::string g17(double v) {
    char text[40];
    std::snprintf(text, sizeof text, "%.17g", v);
    return text;
}

std::string json_vec(const Vec3& v) {
    return "[" + g17(v.x) + ", " + g17(v.y) + ", " + g17(v.z) + "]";
}

// A flat mirror quad: origin, edges; front = normalize(edge_u x edge_v).
struct MirrorQuad {
    Vec3 origin, edge_u, edge_v;
    Vec3 normal() const { return glm::normalize(glm::cross(edge_u, edge_v)); }
    std::string json(const char* material) const {
        return R"({"quad": {"origin": )" + json_vec(origin) + R"(, "edge_u": )" +
               json_vec(edge_u) + R"(, "edge_v": )" + json_vec(edge_v) +
               R"(}, "material": ")" + material + "\"}";
    }
    // Point where the segment p -> q crosses the quad's plane strictly between its ends
    // and inside the quad (edges are orthogonal here), or nullopt.
    std::optional<Vec3> crossing(const Vec3& p, const Vec3& q) const {
        const Vec3 n = normal();
        const double dp = glm::dot(p - origin, n), dq = glm::dot(q - origin, n);
        if (!(dp * dq < 0.0))
            return std::nullopt;
        const Vec3 x = p + (dp / (dp - dq)) * (q - p);
        const double s = glm::dot(x - origin, edge_u) / glm::dot(edge_u, edge_u);
        const double t = glm::dot(x - origin, edge_v) / glm::dot(edge_v, edge_v);
        if (s < 0.0 || s > 1.0 || t < 0.0 || t > 1.0)
            return std::nullopt;
        return x;
    }
    Vec3 mirror(const Vec3& p) const {
        const Vec3 n = normal();
        return p - 2.0 * glm::dot(p - origin, n) * n;
    }
};

// The periscope: light at (0, 0.5, 0) below mirror A (gold, centred (0, 2, 0), facing
// (1, -1, 0)), which sends light along +x to mirror B (silver, centred (2, 2, 0), facing
// (-1, -1, 0)), which sends it down to the floor around x = 2: the twice-mirrored light
// is L'' = (2, 5.5, 0). Both 1.5 m squares; the receiver is a 0.8 m square below B.
constexpr double k_half_diag = 0.75 / std::numbers::sqrt2;  // half the 1.5 m side, per axis
const Vec3 k_periscope_light(0.0, 0.5, 0.0);
const Vec3 k_periscope_intensity(6.0, 5.0, 4.0);
const MirrorQuad k_mirror_a{Vec3(-k_half_diag, 2.0 - k_half_diag, -0.75),
                            Vec3(2 * k_half_diag, 2 * k_half_diag, 0.0), Vec3(0, 0, 1.5)};
MirrorQuad mirror_b(bool flipped) {
    const MirrorQuad front{Vec3(2.0 - k_half_diag, 2.0 + k_half_diag, -0.75),
                           Vec3(2 * k_half_diag, -2 * k_half_diag, 0.0), Vec3(0, 0, 1.5)};
    return flipped ? MirrorQuad{front.origin, front.edge_v, front.edge_u} : front;
}

std::string periscope_scene(bool flip_b, bool blocker, const char* effects = "\"auto\"") {
    return std::string(R"({
  "format": "caustics-scene/1",
  "lights": [{"type": "point", "position": )") + json_vec(k_periscope_light) +
           R"(, "intensity": )" + json_vec(k_periscope_intensity) + R"(}],
  "materials": {
    "gold": {"type": "conductor", "eta": [0.143, 0.375, 1.442], "k": [3.982, 2.385, 1.603]},
    "silver": {"type": "conductor", "eta": [0.155, 0.117, 0.138], "k": [4.828, 3.122, 2.147]},
    "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    )" + k_mirror_a.json("gold") + ",\n    " + mirror_b(flip_b).json("silver") + R"(,
    {"quad": {"origin": [1.6, 0, 0.4], "edge_u": [0.8, 0, 0], "edge_v": [0, 0, -0.8]},
     "material": "floor", "receiver": true})" +
           (blocker ? R"(,
    {"quad": {"origin": [1, 1, -1], "edge_u": [0, 2, 0], "edge_v": [0, 0, 2]},
     "material": "floor"})"
                    : "") +
           R"(
  ],
  "caustics": {"effects": )" + effects + R"(, "grid_resolution": 6}
})";
}

// The RR irradiance at floor point x (normal +y) over the ordered mirror pair (P, Q),
// or nullopt where the path light -> P -> Q -> x does not exist: unfold twice,
// L2 = M_Q(M_P(L)); the ray from L2 to x must cross Q (at b), the ray from M_P(L) to b
// must cross P (at a), and no segment may cross the other mirror. Then
//   E = I F_P(cos_a) F_Q(cos_b) cos_x / |x - L2|^2
// (flat mirrors keep the solid angle: distance along the unfolded path).
std::optional<Spectrum> rr_irradiance(const Vec3& x, const MirrorQuad& p, const MirrorQuad& q,
                                      const scene::Material& mp, const scene::Material& mq) {
    const Vec3 l1 = p.mirror(k_periscope_light), l2 = q.mirror(l1);
    if (!(glm::dot(k_periscope_light - p.origin, p.normal()) > 0.0) ||
        !(glm::dot(x - q.origin, q.normal()) > 0.0) || !(l2.y > x.y))
        return std::nullopt;
    const auto b = q.crossing(x, l2);
    if (!b)
        return std::nullopt;
    const auto a = p.crossing(*b, l1);
    if (!a || q.crossing(k_periscope_light, *a) || p.crossing(*b, x))
        return std::nullopt;
    const double cos_a = std::abs(glm::dot(glm::normalize(*a - k_periscope_light), p.normal()));
    const double cos_b = std::abs(glm::dot(glm::normalize(*b - *a), q.normal()));
    const double d = glm::length(l2 - x), cos_x = (l2.y - x.y) / d;
    return fresnel_conductor(cos_a, mp.eta, mp.k) * fresnel_conductor(cos_b, mq.eta, mq.k) *
           k_periscope_intensity * (cos_x / (d * d));
}

TEST(LightTracerTwoBounce, PeriscopeRRMatchesTheTwiceMirroredLight) {
    const scene::Scene sc = load_scene_text(periscope_scene(false, false));
    ASSERT_TRUE(sc.effects.contains(scene::Chain::RR)) << scene::describe(sc.effects);
    // Only RR photons count (R from either mirror alone also reaches this receiver).
    const std::vector<CoveredChain> rr = chains_of(covered_chains(sc), scene::Chain::RR);
    ASSERT_EQ(rr.size(), 1u);
    EXPECT_EQ(rr[0].objects, (std::vector<std::uint32_t>{0, 1}));
    auto embree = EmbreeScene::build(sc);
    ASSERT_TRUE(embree) << embree.error().message;
    auto lt = LightTracer::create(sc, *embree, rr);
    ASSERT_TRUE(lt) << lt.error().message;
    const MirrorQuad a = k_mirror_a, b = mirror_b(false);
    const scene::Material& gold = sc.material_of(0);
    const scene::Material& silver = sc.material_of(1);
    // The closed form is smooth on the receiver: A then B everywhere, B then A nowhere
    // (checked on a fine grid, so the Gauss-Legendre cell means are accurate).
    const geometry::Receiver& quad = sc.receivers[0].quad;
    for (int i = 0; i <= 40; ++i)
        for (int j = 0; j <= 40; ++j) {
            const Vec3 x = quad.point(i / 40.0, j / 40.0);
            ASSERT_TRUE(rr_irradiance(x, a, b, gold, silver)) << i << " " << j;
            ASSERT_FALSE(rr_irradiance(x, b, a, silver, gold)) << i << " " << j;
        }
    const CellStats cells = trace_cells(*lt, sc, 12'000'000, 21);
    testing_scenes::expect_cells_match(cells, quad, [&](const Vec3& x) {
        return rr_irradiance(x, a, b, gold, silver).value_or(Spectrum(0.0));
    });
}

// Counts the photons of light 0 that land on receiver 0 (of `photons` emitted) after
// chain `chain` (covered_chains(sc) restricted to it, which must be there).
std::uint64_t landed(const scene::Scene& sc, scene::Chain chain, std::uint64_t photons,
                     std::uint64_t seed) {
    const std::vector<CoveredChain> only = chains_of(covered_chains(sc), chain);
    EXPECT_EQ(only.size(), 1u) << scene::describe(sc.effects);
    auto embree = EmbreeScene::build(sc);
    EXPECT_TRUE(embree) << embree.error().message;
    auto lt = LightTracer::create(sc, *embree, only);
    EXPECT_TRUE(lt) << lt.error().message;
    std::uint64_t count = 0;
    SampleRng rng(seed, 0, 0);
    for (std::uint64_t k = 0; k < photons; ++k)
        count += lt->trace_photon(0, photons, rng, nullptr).has_value();
    return count;
}

TEST(LightTracerTwoBounce, SecondMirrorSeenFromBehindOrBlockedSegmentCarriesNothing) {
    // Control: the periscope lands photons.
    constexpr auto rr = scene::Chain::RR;
    EXPECT_GT(landed(load_scene_text(periscope_scene(false, false)), rr, 400'000, 3), 500u);
    // B facing away (its front is (1, 1, 0)): the light from A reaches its back, no R
    // event. (The effect analysis already drops RR here; listed explicitly to trace it.)
    const scene::Scene flipped = load_scene_text(periscope_scene(true, false, R"(["RR"])"));
    EXPECT_FALSE(scene::analyze_effects(flipped).contains(rr));
    EXPECT_EQ(landed(flipped, rr, 400'000, 3), 0u);
    // An opaque wall x = 1 between A and B: the segment x1 -> x2 is blocked.
    EXPECT_EQ(landed(load_scene_text(periscope_scene(false, true)), rr, 400'000, 3), 0u);
}

// A scratch directory for generated meshes (removed with the object).
struct ScratchDir {
    ScratchDir() {
        std::string pattern =
            (std::filesystem::temp_directory_path() / "two_bounce_lt.XXXXXX").string();
        if (!::mkdtemp(pattern.data()))
            throw std::runtime_error("mkdtemp failed");
        path = pattern;
    }
    ~ScratchDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
    std::filesystem::path path;
};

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
        out << "f 1//1 3//1 2//1\nf 4//2 5//2 6//2\n"            // z = -1, z = 1
            << "f 1//3 2//3 5//3\nf 1//3 5//3 4//3\n"            // y = 0
            << "f 1//4 4//4 6//4\nf 1//4 6//4 3//4\n"            // x = 0
            << "f 2//5 3//5 6//5\nf 2//5 6//5 5//5\n";           // hypotenuse
    }
    const auto scene_with_ior = [&](const char* ior) {
        return load_scene_text(std::string(R"({
  "format": "caustics-scene/1",
  "lights": [{"type": "point", "position": [-6, 0.5, 0], "intensity": [1, 1, 1]}],
  "materials": {
    "glass": {"type": "dielectric", "ior": )") + ior + R"(},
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
        std::filesystem::path(CAUSTICS_TEST_MESHES) / ".." / ".." / ".." / "examples";
    struct Case {
        const char* scene;
        std::vector<scene::Chain> chains;
        scene::Chain two_bounce;
    };
    for (const Case& c : {Case{"slab/scene.json", {scene::Chain::T, scene::Chain::TT},
                               scene::Chain::TT},
                          Case{"mirrors/scene.json", {scene::Chain::R, scene::Chain::RR},
                               scene::Chain::RR}}) {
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
