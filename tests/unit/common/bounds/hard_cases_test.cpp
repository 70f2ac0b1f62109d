// SPDX-License-Identifier: Apache-2.0
// Hard cases of the per-triangle bounder (ALGORITHM-precompute §9): grazing light and
// rays, triangles touching or crossing the receiver plane, caustic folds, slivers,
// degenerate triangles, bad shading normals, extreme scales, total internal reflection;
// several paths per tuple (sum, not max); and the analytic flat-mirror bound.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <unordered_map>
#include <vector>

#include <glm/geometric.hpp>

#include "common/bounds/bound_params.h"
#include "common/bounds/triangle_bounder.h"
#include "common/geometry/mesh.h"
#include "common/geometry/receiver.h"
#include "tests/support/forward_oracle.h"
#include "tests/support/path_sampler.h"
#include "tests/support/procedural_meshes.h"

namespace caustics::bounds {
namespace {

namespace ct = caustics::testing;
using scene::Chain;

// One triangle's quadtree may not grow beyond this (default params, one triangle).
constexpr long k_node_cap = 200000;

SpecularTriangle to_bounder(const ct::SpecularTriangle& t) {
    return SpecularTriangle{t.p[0], t.p[1] - t.p[0], t.p[2] - t.p[0],
                            t.n[0], t.n[1] - t.n[0], t.n[2] - t.n[0]};
}

std::vector<ct::SpecularTriangle> triangles_of(const geometry::Mesh& mesh) {
    std::vector<ct::SpecularTriangle> out;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
        out.push_back(ct::specular_triangle(mesh, t));
    return out;
}

geometry::Receiver quad(const Vec3& o, const Vec3& eu, const Vec3& ev) {
    return geometry::Receiver{o, eu, ev};
}

ct::OracleSetup setup_of(const Vec3& light, const geometry::Receiver& rc, int res, Chain chain,
                         double ior = 1.5) {
    ct::OracleSetup s;
    s.light = light;
    s.receiver = rc;
    s.res = res;
    s.event = chain == Chain::R ? ct::SpecularEvent::reflection : ct::SpecularEvent::refraction;
    s.ior = ior;
    return s;
}

double quantile(std::vector<double> v, double q) {
    if (v.empty())
        return 0.0;
    const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[k];
}

using CellMap = std::unordered_map<long, double>;

struct CaseResult {
    std::size_t admissible = 0, unreliable = 0, checked = 0, violations = 0;
    std::size_t on_unbounded = 0, entries = 0, unbounded_entries = 0, bad_values = 0;
    long max_nodes = 0, total_nodes = 0;
    double max_finite = 0.0;  // largest finite bound over all entries
    std::vector<double> ratios;  // bound / E of reliable samples on finite entries
    std::vector<CellMap> maps;   // per triangle
};

// Bounds every triangle, checks the values (no NaN, no +inf, >= 0), the node cap, and
// every sampled admissible path (entry exists; bound >= E - FD error where reliable).
CaseResult check_case(const std::string& label, const std::vector<ct::SpecularTriangle>& tris,
                      const ct::OracleSetup& setup, Chain chain, const BoundParams& params,
                      std::size_t draws, std::uint64_t seed) {
    CaseResult r;
    for (std::size_t k = 0; k < tris.size(); ++k) {
        TriangleJob job;
        job.triangle = to_bounder(tris[k]);
        job.chain = chain;
        job.ior = setup.ior;
        TriangleStats st;
        const auto cells =
            bound_triangle(job, setup.light, setup.receiver, setup.res, params, &st);
        r.max_nodes = std::max(r.max_nodes, st.nodes);
        r.total_nodes += st.nodes;
        EXPECT_LT(st.nodes, k_node_cap) << label << " triangle " << k;
        CellMap m;
        for (const CellBound& c : cells) {
            const bool ok = c.bound >= 0.0 && c.bound <= k_unbounded && c.i >= 0 &&
                            c.j >= 0 && c.i < setup.res && c.j < setup.res;
            if (!ok) {
                if (r.bad_values++ < 5)
                    ADD_FAILURE() << label << ": triangle " << k << " cell (" << c.i << ","
                                  << c.j << ") has bound " << c.bound;
            }
            EXPECT_EQ(m.count(static_cast<long>(c.j) * setup.res + c.i), 0u)
                << label << ": cell listed twice";
            m[static_cast<long>(c.j) * setup.res + c.i] = c.bound;
            ++r.entries;
            if (c.bound >= k_unbounded)
                ++r.unbounded_entries;
            else if (std::isfinite(c.bound))
                r.max_finite = std::max(r.max_finite, c.bound);
        }
        r.maps.push_back(std::move(m));
    }
    std::vector<ct::TriangleRef> refs;
    for (std::size_t k = 0; k < tris.size(); ++k)
        refs.push_back(ct::TriangleRef{0, static_cast<int>(k), tris[k]});
    ct::SampleStats ss;
    const auto samples = draws ? ct::sample_paths(refs, setup, draws, seed, {}, &ss)
                               : std::vector<ct::PathSample>{};
    r.admissible = ss.admissible;
    r.unreliable = ss.unreliable;
    int printed = 0;
    for (const auto& s : samples) {
        const CellMap& m = r.maps[static_cast<std::size_t>(s.triangle)];
        const auto it = m.find(static_cast<long>(s.cell.j) * setup.res + s.cell.i);
        const double e = s.irradiance.value;
        bool violated = it == m.end();
        if (!violated && s.irradiance.reliable) {
            ++r.checked;
            if (it->second >= k_unbounded)
                ++r.on_unbounded;
            else if (e > 0.0)
                r.ratios.push_back(it->second / e);
            violated = e - s.irradiance.error > it->second;
        }
        if (violated) {
            ++r.violations;
            if (printed++ < 10)
                ADD_FAILURE() << label << ": triangle " << s.triangle << " (u,v)=(" << s.u
                              << "," << s.v << ") (u2,v2)=(" << s.u2 << "," << s.v2
                              << ") cell (" << s.cell.i << "," << s.cell.j << ") E=" << e
                              << " +- " << s.irradiance.error
                              << (s.irradiance.reliable ? "" : " (unreliable)") << " bound="
                              << (it == m.end() ? std::string("MISSING")
                                                : std::to_string(it->second));
        }
    }
    std::printf("[hard] %-44s admissible %6zu unreliable %4zu checked %6zu violations %zu "
                "on_unbounded %zu entries %zu (unbounded %zu) max finite %.4g bound/E "
                "median %.3g p99 %.3g nodes max %ld total %ld\n",
                label.c_str(), r.admissible, r.unreliable, r.checked, r.violations,
                r.on_unbounded, r.entries, r.unbounded_entries, r.max_finite,
                quantile(r.ratios, 0.5), quantile(r.ratios, 0.99), r.max_nodes,
                r.total_nodes);
    std::fflush(stdout);
    EXPECT_EQ(r.violations, 0u) << label;
    EXPECT_EQ(r.bad_values, 0u) << label;
    return r;
}

BoundParams defaults() { return BoundParams{}; }

// ---------------------------------------------------------------------------------------

TEST(HardCases, LightAlmostInTrianglePlane) {
    // Mirror in y = 0 (normal +y), light 1e-4 above its plane: grazing incidence. The
    // reflected rays rise by ~1e-4 per 3 m; a narrow wall at x = -3 catches them.
    const auto mirror = triangles_of(ct::square_mirror(Vec3(0.0), 1.0));
    const geometry::Receiver wall =
        quad(Vec3(-3, 0, 3), Vec3(0, 0, -6), Vec3(0, 4e-4, 0));
    const auto r = check_case("LightAlmostInTrianglePlane", mirror,
                              setup_of(Vec3(3, 1e-4, 0), wall, 64, Chain::R), Chain::R,
                              defaults(), 20000, 101);
    EXPECT_GT(r.admissible, 1000u);
    // Exactly in the plane: cos(theta1) = 0, no flux, no entries (§9.5).
    const auto flat = check_case("LightInTrianglePlane (h = 0)", mirror,
                                 setup_of(Vec3(3, 0, 0), wall, 64, Chain::R), Chain::R,
                                 defaults(), 2000, 102);
    EXPECT_EQ(flat.entries, 0u);
    EXPECT_EQ(flat.admissible, 0u);
}

TEST(HardCases, ReflectedRaysAlmostParallelToReceiver) {
    // Mirror in y = 0, light (-2, 1, 0): the ray through x1 = (x, 0, z) has direction
    // (x + 2, 1, z). The receiver plane has normal (1, -2, 0) / sqrt 5, so n . d = x: rays
    // from x ~ 0 are parallel to it (k2 = 0 inside boxes), rays from x < 0 hit it ever
    // farther away, rays from x > 0 leave it behind.
    const auto mirror = triangles_of(ct::square_mirror(Vec3(0.0), 1.0));
    const Vec3 along = 4.0 * Vec3(2, 1, 0), across(0, 0, 4);
    const geometry::Receiver rc = quad(Vec3(3, 3, 0) - 0.5 * along - 0.5 * across, along,
                                       across);
    const auto r = check_case("ReflectedRaysAlmostParallelToReceiver", mirror,
                              setup_of(Vec3(-2, 1, 0), rc, 64, Chain::R), Chain::R,
                              defaults(), 40000, 103);
    EXPECT_GT(r.admissible, 500u);
}

// A tilted mirror triangle facing the light, one edge at height `base_y`.
std::vector<ct::SpecularTriangle> tilted_triangle(double base_y) {
    ct::SpecularTriangle t;
    t.p = {Vec3(-0.5, base_y, 0), Vec3(0.5, base_y, 0), Vec3(0, base_y + 1.0, -0.5)};
    const Vec3 g = glm::normalize(glm::cross(t.p[1] - t.p[0], t.p[2] - t.p[0]));
    t.n = {g, g, glm::normalize(g + Vec3(0.1, 0, 0))};
    return {t};
}

const geometry::Receiver k_floor = quad(Vec3(-3, 0, 3), Vec3(6, 0, 0), Vec3(0, 0, -6));

TEST(HardCases, TriangleTouchingReceiverPlane) {
    const auto tri = tilted_triangle(0.0);
    ASSERT_GT(glm::cross(tri[0].p[1] - tri[0].p[0], tri[0].p[2] - tri[0].p[0]).z, 0.0);
    const auto r = check_case("TriangleTouchingReceiverPlane", tri,
                              setup_of(Vec3(0.2, 3, 2), k_floor, 128, Chain::R), Chain::R,
                              defaults(), 40000, 104);
    EXPECT_GT(r.admissible, 1000u);
}

TEST(HardCases, TriangleCrossingReceiverPlane) {
    const auto tri = tilted_triangle(-0.3);
    const auto r = check_case("TriangleCrossingReceiverPlane", tri,
                              setup_of(Vec3(0.2, 3, 2), k_floor, 128, Chain::R), Chain::R,
                              defaults(), 40000, 105);
    EXPECT_GT(r.admissible, 1000u);
}

// folding_mirror under a light far above, receiver y = 0.3 (x in [-0.5, 1.5],
// z in [-1.5, 1.5]): the map folds near x = 0.42 (procedural_meshes.h).
const geometry::Receiver k_fold_receiver =
    quad(Vec3(-0.5, 0.3, 1.5), Vec3(2, 0, 0), Vec3(0, 0, -3));

TEST(HardCases, CausticFoldInsideBox) {
    const auto tri = triangles_of(ct::folding_mirror(2.0));
    const auto r = check_case("CausticFoldInsideBox", tri,
                              setup_of(Vec3(0, 20, 0), k_fold_receiver, 128, Chain::R),
                              Chain::R, defaults(), 60000, 106);
    EXPECT_GT(r.admissible, 10000u);
    EXPECT_GT(r.unbounded_entries, 0u) << "a fold has no finite bound near det J = 0";
}

TEST(HardCases, SumOverSeveralPaths) {
    const geometry::Mesh mesh = ct::folding_mirror(2.0);
    const ct::SpecularTriangle tri = ct::specular_triangle(mesh, 0);
    const int res = 64;
    const ct::OracleSetup setup = setup_of(Vec3(0, 20, 0), k_fold_receiver, res, Chain::R);
    TriangleJob job;
    job.triangle = to_bounder(tri);
    job.chain = Chain::R;
    TriangleStats st, st_max;
    const BoundParams params = defaults();
    CellMap sum_map, max_map;
    for (const CellBound& c :
         bound_triangle(job, setup.light, setup.receiver, res, params, &st))
        sum_map[static_cast<long>(c.j) * res + c.i] = c.bound;
    for (const CellBound& c :
         bound_triangle_max_only(job, setup.light, setup.receiver, res, params, &st_max))
        max_map[static_cast<long>(c.j) * res + c.i] = c.bound;
    EXPECT_LT(st.nodes, k_node_cap);
    int two_path_points = 0, max_only_below_sum = 0, checked = 0;
    // Points on z = 0 (v2 = 0.5) across the fold (x = -0.5 + 2 u2) and slightly off it.
    for (double v2 : {0.5, 0.47, 0.53, 0.44, 0.56}) {
        for (double u2 = 0.20; u2 <= 0.5; u2 += 0.01) {
            const Vec2 target(u2, v2);
            const ct::PathSum ps = ct::sum_of_paths(tri, setup, target);
            if (ps.solutions.empty())
                continue;
            const geometry::CellIndex cell = geometry::cell_of(target, res);
            const long key = static_cast<long>(cell.j) * res + cell.i;
            const auto it = sum_map.find(key);
            ASSERT_NE(it, sum_map.end()) << "no entry at (" << u2 << "," << v2 << ")";
            if (ps.solutions.size() >= 2)
                ++two_path_points;
            if (!ps.reliable)
                continue;
            ++checked;
            EXPECT_GE(it->second, ps.irradiance - ps.error)
                << "(u2,v2)=(" << u2 << "," << v2 << ") paths " << ps.solutions.size()
                << " sum E " << ps.irradiance;
            const auto mt = max_map.find(key);
            const double max_only = mt == max_map.end() ? 0.0 : mt->second;
            if (max_only < ps.irradiance - ps.error)
                ++max_only_below_sum;
            std::printf("[sum] (u2,v2)=(%.4f,%.2f) paths %zu sum E %.5g (%s) bound %.5g "
                        "max-only %.5g\n",
                        u2, v2, ps.solutions.size(), ps.irradiance,
                        ps.solutions.size() >= 2
                            ? (std::to_string(ps.solutions[0].irradiance.value) + " + " +
                               std::to_string(ps.solutions[1].irradiance.value))
                                  .c_str()
                            : "one path",
                        it->second, max_only);
        }
    }
    std::printf("[sum] two-path points %d, checked %d, max-only bound below the sum at %d "
                "points; nodes %ld (max-only %ld)\n",
                two_path_points, checked, max_only_below_sum, st.nodes, st_max.nodes);
    EXPECT_GT(two_path_points, 0) << "the setup should have points with two paths";
    EXPECT_GT(checked, 0);
}

TEST(HardCases, SliverTriangle) {
    const auto tri = triangles_of(ct::sliver_triangle(Vec3(-1, 0, 0), Vec3(1, 0, 0), 1e-6));
    const geometry::Receiver rc = quad(Vec3(-2, 1, 2), Vec3(4, 0, 0), Vec3(0, 0, -4));
    const auto r = check_case("SliverTriangle", tri,
                              setup_of(Vec3(0.3, 2, 0.5), rc, 128, Chain::R), Chain::R,
                              defaults(), 20000, 107);
    EXPECT_GT(r.admissible, 1000u);
    EXPECT_GT(r.entries, 0u);
    const auto t = check_case("SliverTriangle T", tri,
                              setup_of(Vec3(0.3, 2, 0.5), quad(Vec3(-2, -1, 2), Vec3(4, 0, 0),
                                                               Vec3(0, 0, -4)),
                                       128, Chain::T),
                              Chain::T, defaults(), 20000, 108);
    EXPECT_GT(t.admissible, 1000u);
}

TEST(HardCases, ZeroAreaTriangle) {
    const geometry::Mesh mesh = ct::zero_area_triangle(Vec3(0.0), Vec3(1, 0, 0));
    const ct::SpecularTriangle raw = ct::specular_triangle(mesh, 0);
    // Also a triangle with three identical corners.
    ct::SpecularTriangle point;
    point.p = {Vec3(0.2, 0, 0), Vec3(0.2, 0, 0), Vec3(0.2, 0, 0)};
    point.n = {Vec3(0, 1, 0), Vec3(0, 1, 0), Vec3(0, 1, 0)};
    const geometry::Receiver rc = quad(Vec3(-2, 1, 2), Vec3(4, 0, 0), Vec3(0, 0, -4));
    for (Chain chain : {Chain::R, Chain::T}) {
        for (const ct::SpecularTriangle& t : {raw, point}) {
            const auto r = check_case(std::string("ZeroAreaTriangle ") +
                                          std::string(scene::chain_name(chain)),
                                      {t}, setup_of(Vec3(0.3, 2, 0.5), rc, 64, chain), chain,
                                      defaults(), 1000, 109);
            EXPECT_EQ(r.entries, 0u);
            EXPECT_EQ(r.admissible, 0u);
        }
    }
}

TEST(HardCases, FlippedShadingNormals) {
    // A wavy sheet around y = 0 with its normals negated (now pointing -y, against g).
    geometry::Mesh sheet = ct::wavy_sheet(4, 0.08, 1.0, Vec3(0.0), 1.0);
    ct::flip_normals(sheet);
    const auto tris = triangles_of(sheet);
    const geometry::Receiver below = quad(Vec3(-3, -1.5, -3), Vec3(6, 0, 0), Vec3(0, 0, 6));
    const geometry::Receiver above = quad(Vec3(-3, 1.5, 3), Vec3(6, 0, 0), Vec3(0, 0, -6));
    // R, light above: the light is behind every shading normal: no admissible path.
    const auto r_above = check_case("FlippedShadingNormals R light above", tris,
                                    setup_of(Vec3(0.3, 3, 0.2), above, 64, Chain::R),
                                    Chain::R, defaults(), 5000, 110);
    EXPECT_EQ(r_above.admissible, 0u);
    // R, light below: shading normals and the light agree again.
    const auto r_below = check_case("FlippedShadingNormals R light below", tris,
                                    setup_of(Vec3(0.3, -3, 0.2), below, 64, Chain::R),
                                    Chain::R, defaults(), 20000, 111);
    EXPECT_GT(r_below.admissible, 1000u);
    // T, light above: every path now "exits" (eta = ior); light below: enters.
    const auto t_above = check_case("FlippedShadingNormals T light above", tris,
                                    setup_of(Vec3(0.3, 3, 0.2), below, 64, Chain::T),
                                    Chain::T, defaults(), 20000, 112);
    EXPECT_GT(t_above.admissible, 1000u);
    const auto t_below = check_case("FlippedShadingNormals T light below", tris,
                                    setup_of(Vec3(0.3, -3, 0.2), above, 64, Chain::T),
                                    Chain::T, defaults(), 20000, 113);
    EXPECT_GT(t_below.admissible, 1000u);
}

TEST(HardCases, ZeroShadingNormals) {
    // Raw triangles (no loader repair): all corner normals zero, and one zero corner
    // (the interpolated normal vanishes at that corner only).
    ct::SpecularTriangle zero;
    zero.p = {Vec3(-1, 0, -1), Vec3(-1, 0, 1), Vec3(1, 0, 0)};
    zero.n = {Vec3(0.0), Vec3(0.0), Vec3(0.0)};
    ASSERT_GT(zero.geometric_normal().y, 0.0);
    ct::SpecularTriangle one = zero;
    one.n = {Vec3(0.0), Vec3(0, 1, 0), Vec3(0.1, 1, 0)};
    const geometry::Receiver above = quad(Vec3(-3, 1.5, 3), Vec3(6, 0, 0), Vec3(0, 0, -6));
    const geometry::Receiver below = quad(Vec3(-3, -1.5, -3), Vec3(6, 0, 0), Vec3(0, 0, 6));
    for (Chain chain : {Chain::R, Chain::T}) {
        const auto& rc = chain == Chain::R ? above : below;
        const std::string name(scene::chain_name(chain));
        // No path exists (n = 0 everywhere). The node cap is lowered to just above
        // k_node_cap so that a quadtree that never stops fails the node assertion in
        // seconds instead of running to the default 2e6 nodes per pass (minutes).
        BoundParams capped = defaults();
        capped.max_nodes_per_triangle = k_node_cap + 1;
        const auto z = check_case("ZeroShadingNormals all zero " + name, {zero},
                                  setup_of(Vec3(0.3, 3, 0.2), rc, 64, chain), chain, capped,
                                  2000, 114);
        EXPECT_EQ(z.admissible, 0u);
        // (Reported, not asserted: the entries it leaves are k_unbounded, which is
        // conservative, only wasteful.)
        const auto o = check_case("ZeroShadingNormals one zero corner " + name, {one},
                                  setup_of(Vec3(0.3, 3, 0.2), rc, 64, chain), chain,
                                  defaults(), 20000, 115);
        EXPECT_GT(o.admissible, 1000u);
    }
}

// Uniform scaling by s: E scales exactly as 1 / s^2 (E = h x_u / (r^3 |det J|): h, r ~ s,
// x_u ~ 1, det J ~ 1). Every decision of the quadtree is scale-free in exact arithmetic
// (sign tests, ratios; alpha, sigma, min_box dimensionless); only the absolute floor
// min_irradiance_floor = 1e-12 is not, and the E values here stay above 1e-9 at s = 1e3.
// So s^2 * (max finite bound) and the bound / E ratios may differ only by rounding and the
// rare flip of a borderline decision: a relative tolerance of 1e-3 is generous for
// rounding yet far below the factor 1e6 a wrong power of s would give.
void check_scaling(Real s, const char* name) {
    const geometry::Mesh sheet = ct::wavy_sheet(3, 0.08, 1.0, Vec3(0.0), 1.0);
    const geometry::Receiver rc = quad(Vec3(-3, 1.5, 3), Vec3(6, 0, 0), Vec3(0, 0, -6));
    const ct::OracleSetup base = setup_of(Vec3(0.3, 3, 0.2), rc, 64, Chain::R);
    const ct::OracleSetup sc = ct::scaled(base, s);
    const auto tris = triangles_of(sheet);
    const auto tris_s = triangles_of(ct::scaled(sheet, s));
    const auto r1 = check_case(std::string(name) + " s = 1", tris, base, Chain::R, defaults(),
                               20000, 116);
    const auto rs = check_case(std::string(name) + " s = scaled", tris_s, sc, Chain::R,
                               defaults(), 20000, 116);
    ASSERT_GT(r1.max_finite, 0.0);
    ASSERT_GT(rs.max_finite, 0.0);
    const double expected = r1.max_finite / (s * s);
    std::printf("[scale] s = %g: max finite bound %.6g, s^2 * it %.6g (s = 1: %.6g), "
                "entries %zu vs %zu, median bound/E %.6g vs %.6g, nodes %ld vs %ld\n",
                s, rs.max_finite, rs.max_finite * s * s, r1.max_finite, rs.entries,
                r1.entries, quantile(rs.ratios, 0.5), quantile(r1.ratios, 0.5),
                rs.total_nodes, r1.total_nodes);
    EXPECT_NEAR(rs.max_finite / expected, 1.0, 1e-3);
    EXPECT_NEAR(quantile(rs.ratios, 0.5) / quantile(r1.ratios, 0.5), 1.0, 1e-3);
    EXPECT_NEAR(quantile(rs.ratios, 0.99) / quantile(r1.ratios, 0.99), 1.0, 1e-3);
    EXPECT_EQ(rs.admissible, r1.admissible);
}

TEST(HardCases, ScaledByOneThousandth) { check_scaling(1e-3, "ScaledByOneThousandth"); }
TEST(HardCases, ScaledByOneThousand) { check_scaling(1e3, "ScaledByOneThousand"); }

TEST(HardCases, RefractionNearCriticalAngleEtaAboveOne) {
    // Light inside the medium at depth 1 below the interface y = 0 (normals +y, into the
    // air): every path exits with eta = 1.5; the critical radius is
    // tan(asin(1 / 1.5)) = 0.894. A large receiver above catches near-grazing rays.
    const double critical = std::tan(std::asin(1.0 / 1.5));
    const Vec3 light(0, -1, 0);
    const geometry::Receiver sky = quad(Vec3(-20, 1, 20), Vec3(40, 0, 0), Vec3(0, 0, -40));
    auto flat = [](Vec3 a, Vec3 b, Vec3 c) {
        ct::SpecularTriangle t;
        t.p = {a, b, c};
        if (t.geometric_normal().y < 0)
            std::swap(t.p[1], t.p[2]);
        t.n = {Vec3(0, 1, 0), Vec3(0, 1, 0), Vec3(0, 1, 0)};
        return t;
    };
    // Straddles the critical circle: r from 0.6 to ~1.2 along +x.
    const auto straddle = flat(Vec3(0.6, 0, -0.2), Vec3(1.2, 0, -0.2), Vec3(0.9, 0, 0.3));
    // Just inside the critical circle (grazing exit, no TIR).
    const auto inside = flat(Vec3(0.80, 0, -0.05), Vec3(critical - 1e-4, 0, 0),
                             Vec3(0.80, 0, 0.05));
    // Entirely beyond it (total internal reflection everywhere).
    const auto tir = flat(Vec3(1.0, 0, -0.2), Vec3(1.6, 0, -0.2), Vec3(1.3, 0, 0.3));
    const ct::OracleSetup setup = setup_of(light, sky, 128, Chain::T, 1.5);
    const auto a = check_case("RefractionNearCritical straddling", {straddle}, setup,
                              Chain::T, defaults(), 40000, 117);
    EXPECT_GT(a.admissible, 1000u);
    const auto b = check_case("RefractionNearCritical just inside", {inside}, setup, Chain::T,
                              defaults(), 40000, 118);
    EXPECT_GT(b.admissible, 1000u);
    const auto c = check_case("RefractionNearCritical all TIR", {tir}, setup, Chain::T,
                              defaults(), 5000, 119);
    EXPECT_EQ(c.admissible, 0u);
    EXPECT_EQ(c.entries, 0u) << "total internal reflection everywhere: no entries";
}

TEST(HardCases, LightOnReceiverPlane) {
    // Mirror facing down at y = 1, light in the receiver plane y = 0.
    const auto mirror = triangles_of(ct::square_mirror(Vec3(0, 1, 0), 0.5, 180.0));
    ASSERT_LT(mirror[0].geometric_normal().y, 0.0);
    const auto r = check_case("LightOnReceiverPlane", mirror,
                              setup_of(Vec3(0.5, 0, 0.2), k_floor, 128, Chain::R), Chain::R,
                              defaults(), 40000, 120);
    EXPECT_GT(r.admissible, 1000u);
    const auto t = check_case("LightOnReceiverPlane T", mirror,
                              setup_of(Vec3(0.5, 0, 0.2), quad(Vec3(-3, 2, 3), Vec3(6, 0, 0),
                                                               Vec3(0, 0, -6)),
                                       128, Chain::T),
                              Chain::T, defaults(), 40000, 121);
    EXPECT_GT(t.admissible, 1000u);
}

// ---------------------------------------------------------------------------------------
// Analytic: a flat mirror images the light; at a receiver point x2 whose segment from the
// image pL' crosses the mirror triangle, E = cos(theta2) / |x2 - pL'|^2 (unit intensity).

TEST(Analytic, FlatMirrorMatchesImageIrradiance) {
    const geometry::Mesh mesh = ct::square_mirror(Vec3(0, 1, 0), 0.5);
    const Vec3 light(0.3, 2, 0.2), image(0.3, 0, 0.2);
    const geometry::Receiver rc = quad(Vec3(-3, 3, 3), Vec3(6, 0, 0), Vec3(0, 0, -6));
    const int res = 128;
    const Vec3 n_r = rc.normal();
    std::vector<double> ratios;
    std::size_t cells = 0, unbounded = 0, violations = 0;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        const ct::SpecularTriangle tri = ct::specular_triangle(mesh, t);
        TriangleJob job;
        job.triangle = to_bounder(tri);
        job.chain = Chain::R;
        TriangleStats st;
        const auto out = bound_triangle(job, light, rc, res, defaults(), &st);
        EXPECT_LT(st.nodes, k_node_cap);
        const Vec3 g = tri.geometric_normal();
        for (const CellBound& c : out) {
            ASSERT_TRUE(c.bound >= 0.0 && c.bound <= k_unbounded);
            double e_max = 0.0;
            constexpr int k = 6;  // k x k points per cell, edges included
            for (int a = 0; a <= k; ++a)
                for (int b = 0; b <= k; ++b) {
                    // Cell (i, j) is half-open: stay just below its upper edges.
                    const double fa = a / double(k) * (1.0 - 1e-9);
                    const double fb = b / double(k) * (1.0 - 1e-9);
                    const Vec2 uv((c.i + fa) / res, (c.j + fb) / res);
                    const Vec3 x2 = rc.point(uv);
                    // Segment image -> x2 crosses the triangle's plane y = 1 at x1.
                    const Vec3 d = x2 - image;
                    const double tt = glm::dot(tri.p[0] - image, g) / glm::dot(d, g);
                    const Vec3 x1 = image + tt * d;
                    // Barycentrics of x1.
                    const Vec3 e1 = tri.p[1] - tri.p[0], e2 = tri.p[2] - tri.p[0];
                    const Vec3 q = x1 - tri.p[0];
                    const double d11 = glm::dot(e1, e1), d12 = glm::dot(e1, e2),
                                 d22 = glm::dot(e2, e2);
                    const double q1 = glm::dot(q, e1), q2 = glm::dot(q, e2);
                    const double det = d11 * d22 - d12 * d12;
                    const double u = (q1 * d22 - q2 * d12) / det,
                                 v = (d11 * q2 - d12 * q1) / det;
                    if (!(u >= 0 && v >= 0 && u + v <= 1 && tt > 0 && tt < 1))
                        continue;
                    const double r2 = glm::dot(d, d);
                    const double e = std::fabs(glm::dot(d, n_r)) / std::sqrt(r2) / r2;
                    e_max = std::max(e_max, e);
                    if (c.bound < e * (1 - 1e-9)) {
                        if (violations++ < 10)
                            ADD_FAILURE() << "triangle " << t << " cell (" << c.i << ","
                                          << c.j << ") point (" << uv.x << "," << uv.y
                                          << ") E " << e << " > bound " << c.bound;
                    }
                }
            if (e_max <= 0.0)
                continue;  // touched only by the closed cell span
            ++cells;
            if (c.bound >= k_unbounded)
                ++unbounded;
            else
                ratios.push_back(c.bound / e_max);
        }
    }
    const double median = quantile(ratios, 0.5), p99 = quantile(ratios, 0.99);
    std::printf("[analytic] lit cells %zu (unbounded %zu) bound/E_max median %.4f p99 %.4f "
                "min %.6f\n",
                cells, unbounded, median, p99,
                ratios.empty() ? 0.0 : *std::min_element(ratios.begin(), ratios.end()));
    EXPECT_EQ(violations, 0u);
    EXPECT_GT(cells, 100u);
    EXPECT_EQ(unbounded, 0u);
    EXPECT_LT(median, 2.0);
    EXPECT_GE(median, 1.0);
}

}  // namespace
}  // namespace caustics::bounds
