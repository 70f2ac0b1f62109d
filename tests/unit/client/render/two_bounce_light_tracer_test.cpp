// SPDX-License-Identifier: Apache-2.0
// The light tracer on RR chains (issue 12) against a closed form computed without the
// renderer: a gold + silver periscope (the twice-mirrored light, Fresnel per mirror and
// channel), and the vertex rules of CONTRACT.md "Admissible vertex" at the second vertex
// (a mirror seen from behind) and on the segment between the vertices (a blocker).
// Glass (TT) is in two_bounce_glass_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "client/render/light_tracer.h"
#include "tests/unit/client/render/render_test_scenes.h"
#include "tests/unit/client/render/two_bounce_lt_util.h"

namespace caustics::render {
namespace {

using testing_scenes::CellStats;
using testing_scenes::load_scene_text;
using testing_scenes::trace_cells;
using two_bounce_testing::chains_of;
using two_bounce_testing::json_vec;
using two_bounce_testing::landed;

// A flat mirror quad: origin, edges; front = normalize(edge_u x edge_v).
struct MirrorQuad {
    Vec3 origin, edge_u, edge_v;
    Vec3 normal() const { return glm::normalize(glm::cross(edge_u, edge_v)); }
    std::string json(const char* material) const {
        return R"({"quad": {"origin": )" + json_vec(origin) + R"(, "edge_u": )" +
               json_vec(edge_u) + R"(, "edge_v": )" + json_vec(edge_v) + R"(}, "material": ")" +
               material + "\"}";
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
  "lights": [{"type": "point", "position": )") +
           json_vec(k_periscope_light) + R"(, "intensity": )" +
           json_vec(k_periscope_intensity) + R"(}],
  "materials": {
    "gold": {"type": "conductor", "eta": [0.143, 0.375, 1.442], "k": [3.982, 2.385, 1.603]},
    "silver": {"type": "conductor", "eta": [0.155, 0.117, 0.138], "k": [4.828, 3.122, 2.147]},
    "floor": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}
  },
  "objects": [
    )" + k_mirror_a.json("gold") +
           ",\n    " + mirror_b(flip_b).json("silver") + R"(,
    {"quad": {"origin": [1.6, 0, 0.4], "edge_u": [0.8, 0, 0], "edge_v": [0, 0, -0.8]},
     "material": "floor", "receiver": true})" +
           (blocker ? R"(,
    {"quad": {"origin": [1, 1, -1], "edge_u": [0, 2, 0], "edge_v": [0, 0, 2]},
     "material": "floor"})"
                    : "") +
           R"(
  ],
  "caustics": {"effects": )" +
           effects + R"(, "grid_resolution": 6}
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
    const CellStats cells = trace_cells(*lt, sc, 8'000'000, 21);
    testing_scenes::expect_cells_match(cells, quad, [&](const Vec3& x) {
        return rr_irradiance(x, a, b, gold, silver).value_or(Spectrum(0.0));
    });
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

}  // namespace
}  // namespace caustics::render
