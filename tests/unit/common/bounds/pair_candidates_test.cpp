// SPDX-License-Identifier: Apache-2.0
// Soundness of the two-bounce pair pruning (common/bounds/pair_candidates.h) against the
// brute-force photon tracer (tests/support/photon_oracle.h): seeded photons from the point
// light through exactly two specular events of the chain to the receiver give pairs
// (t1, t2) that must all be candidates. Scenes: the shared meshes as glass (TT, several
// ior, one below 1), two facing mirrors (RR), a glass sheet with a mirror (RT, TR), and a
// prism (adjacent facets, ALGORITHM-two-bounce §8.7). Every case prints its photon and
// stage counts ("[pairs]" lines; figures in docs/PERFORMANCE.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "common/bounds/chain_polynomials.h"
#include "common/bounds/pair_candidates.h"
#include "common/geometry/mesh.h"
#include "common/geometry/transform.h"
#include "tests/support/photon_oracle.h"
#include "tests/support/photon_scene.h"
#include "tests/support/procedural_meshes.h"

namespace caustics {
namespace {

using bounds::PairStageCounts;
using bounds::SpecularTriangle;
using bounds::TrianglePair;
using scene::Chain;
using testing::PhotonMaterial;
using testing::PhotonPath;
using testing::PhotonTriangle;

geometry::Mesh load_mesh(const std::string& file, const Vec3& offset) {
    return testing::load_translated(std::string(CAUSTICS_TEST_MESHES) + "/" + file, offset);
}

using testing::floor_receiver;
using testing::grid_mirror;
using testing::make_scene;
using testing::PairScene;

// Photons with the weaker conductor rule (a superset of paths) and visibility 1 on the
// last segment (as the tables take it).
std::vector<PhotonPath> trace_photons(const PairScene& s, std::size_t count,
                                      std::uint64_t seed) {
    testing::PhotonOptions options;
    options.geometric_side_rule = false;
    options.last_segment_unoccluded = true;
    return testing::trace_photons(s, count, seed, options);
}

struct ChainCheck {
    std::size_t photons_on_chain = 0;  // photons reaching the receiver after the 2 events
    std::size_t distinct_pairs = 0;
    std::size_t missing = 0;
    PairStageCounts counts;
    std::vector<TrianglePair> candidates;
};

// Checks every photon pair of `chain` against candidate_pairs over the triangles of the
// chain's materials (vertex 1 / vertex 2 lists, both in scene order).
ChainCheck check_chain(const PairScene& s, const std::vector<PhotonPath>& paths, Chain chain,
                       const bounds::PairOptions& options = {}) {
    const bool r1 = chain == Chain::RR || chain == Chain::RT;
    const bool r2 = chain == Chain::RR || chain == Chain::TR;
    std::vector<SpecularTriangle> first, second;
    std::vector<double> first_ior, second_ior;
    std::vector<std::int64_t> first_of(s.tris.size(), -1), second_of(s.tris.size(), -1);
    for (std::size_t g = 0; g < s.tris.size(); ++g) {
        const bool conductor = s.photon[g].material == PhotonMaterial::conductor;
        if (conductor == r1) {
            first_of[g] = static_cast<std::int64_t>(first.size());
            first.push_back(s.tris[g]);
            first_ior.push_back(s.photon[g].ior);
        }
        if (conductor == r2) {
            second_of[g] = static_cast<std::int64_t>(second.size());
            second.push_back(s.tris[g]);
            second_ior.push_back(s.photon[g].ior);
        }
    }
    ChainCheck out;
    out.candidates = bounds::candidate_pairs(chain, first, first_ior, second, second_ior,
                                             s.light, s.receiver, options, &out.counts);
    std::set<TrianglePair> seen;
    for (const PhotonPath& p : paths) {
        if (p.end != testing::PhotonEnd::receiver || p.events != 2 ||
            p.vertex[0].reflection != r1 || p.vertex[1].reflection != r2 ||
            (!options.receiver_two_sided && !p.receiver_front))
            continue;
        ++out.photons_on_chain;
        const std::int64_t i = first_of[p.vertex[0].triangle],
                           j = second_of[p.vertex[1].triangle];
        EXPECT_GE(i, 0);
        EXPECT_GE(j, 0);
        seen.insert({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
    }
    out.distinct_pairs = seen.size();
    for (const TrianglePair& pair : seen)
        if (!std::binary_search(out.candidates.begin(), out.candidates.end(), pair)) {
            if (out.missing++ < 5)
                ADD_FAILURE() << s.name << " " << scene::chain_name(chain) << ": traced pair ("
                              << pair.first << ", " << pair.second << ") is not a candidate";
        }
    const PairStageCounts& c = out.counts;
    EXPECT_EQ(c.all, static_cast<std::uint64_t>(first.size()) * second.size());
    EXPECT_TRUE(c.all >= c.distinct && c.distinct >= c.facing && c.facing >= c.direction &&
                c.direction >= c.sides && c.sides >= c.half_vector &&
                c.half_vector >= c.domain);
    EXPECT_EQ(c.domain, out.candidates.size());
    EXPECT_TRUE(std::is_sorted(out.candidates.begin(), out.candidates.end()));
    std::printf(
        "[pairs] %s %s: photons on chain %zu, distinct pairs %zu, missing %zu | all %llu "
        "distinct %llu facing %llu direction %llu sides %llu half_vector %llu domain %llu "
        "(pruned %.3f %%)\n",
        s.name.c_str(), std::string(scene::chain_name(chain)).c_str(), out.photons_on_chain,
        out.distinct_pairs, out.missing, static_cast<unsigned long long>(c.all),
        static_cast<unsigned long long>(c.distinct), static_cast<unsigned long long>(c.facing),
        static_cast<unsigned long long>(c.direction), static_cast<unsigned long long>(c.sides),
        static_cast<unsigned long long>(c.half_vector),
        static_cast<unsigned long long>(c.domain),
        c.all ? 100.0 * (1.0 - static_cast<double>(c.domain) / static_cast<double>(c.all))
              : 0.0);
    return out;
}

constexpr std::size_t k_photons = 100000;

// One glass mesh (TT), `min_pairs`: distinct traced pairs required (not vacuous).
void check_glass(const std::string& file, const Vec3& offset, double ior, const Vec3& light,
                 std::size_t min_pairs, std::uint64_t seed) {
    const PairScene s = make_scene(file + " ior " + std::to_string(ior).substr(0, 4),
                                   {{load_mesh(file, offset), PhotonMaterial::dielectric, ior}},
                                   light, floor_receiver());
    const auto paths = trace_photons(s, k_photons, seed);
    const ChainCheck c = check_chain(s, paths, Chain::TT);
    EXPECT_EQ(c.missing, 0u);
    EXPECT_GE(c.distinct_pairs, min_pairs);
    EXPECT_LT(c.counts.domain, c.counts.all / 4) << "the pruning removes little";
}

// Light, placements: ALGORITHM-two-bounce §9.2 (slab: light (1, 2, -2), floor y = 0; the
// unit balls lifted off the floor that would cut them).
TEST(PairCandidatesOracle, SlabGlassTT) {
    check_glass("slab.obj", Vec3(0.0), 1.5, Vec3(1.0, 2.0, -2.0), 200, 11);
}
TEST(PairCandidatesOracle, Ball80GlassTT) {
    check_glass("ball80.obj", Vec3(0.0, 1.2, 0.0), 1.5, Vec3(0.3, 5.0, -0.4), 50, 12);
}
TEST(PairCandidatesOracle, Ball80LessDenseTT) {  // ior < 1: h || +n_inc at both vertices
    check_glass("ball80.obj", Vec3(0.0, 1.2, 0.0), 0.75, Vec3(0.3, 5.0, -0.4), 30, 13);
}
TEST(PairCandidatesOracle, Ball320DenseTT) {  // ior 2: strong bending, TIR inside
    check_glass("ball320.obj", Vec3(0.0, 1.2, 0.0), 2.0, Vec3(0.3, 5.0, -0.4), 100, 14);
}
TEST(PairCandidatesOracle, Bunny200GlassTT) {
    check_glass("bunny200.obj", Vec3(0.0, 0.3, 0.0), 1.33, Vec3(1.0, 3.0, -2.0), 50, 15);
}
TEST(PairCandidatesOracle, StdsphereGlassTT) {
    check_glass("stdsphere.obj", Vec3(0.0, 1.3, 0.0), 1.5, Vec3(0.3, 5.0, -0.4), 200, 16);
}

// A one-sided receiver (PairOptions::receiver_two_sided = false): the wall x = 0 below
// ball80 (y in [-3, 0.5], facing -x) sees the light that leaves the ball's two halves from
// both sides; t2 wholly on its back side (x > 0) are dropped, every front-side pair stays.
TEST(PairCandidatesOracle, OneSidedReceiver) {
    const PairScene s = make_scene(
        "ball80 over a one-sided wall",
        {{load_mesh("ball80.obj", Vec3(0.0, 1.5, 0.0)), PhotonMaterial::dielectric, 1.5}},
        Vec3(0.1, 5.0, 0.1),
        geometry::Receiver{Vec3(0.0, -3.0, -3.0), Vec3(0.0, 0.0, 6.0), Vec3(0.0, 3.5, 0.0)});
    const auto paths = trace_photons(s, k_photons, 18);
    const ChainCheck both = check_chain(s, paths, Chain::TT);
    bounds::PairOptions front_only;
    front_only.receiver_two_sided = false;
    const ChainCheck front = check_chain(s, paths, Chain::TT, front_only);
    EXPECT_EQ(both.missing, 0u);
    EXPECT_EQ(front.missing, 0u);
    EXPECT_GE(front.distinct_pairs, 10u);
    EXPECT_GT(both.distinct_pairs, front.distinct_pairs);  // some arrive from below
    EXPECT_LT(front.counts.facing, both.counts.facing);
    EXPECT_LT(front.candidates.size(), both.candidates.size());
}

// Two facing mirrors (x = -1 facing +x, x = +1 facing -x), light between them above.
TEST(PairCandidatesOracle, FacingMirrorsRR) {
    const PairScene s =
        make_scene("facing mirrors",
                   {{grid_mirror(-1.0, 1.0, 8), PhotonMaterial::conductor, 1.0},
                    {grid_mirror(1.0, -1.0, 8), PhotonMaterial::conductor, 1.0}},
                   Vec3(-0.3, 3.0, 0.2), floor_receiver());
    const auto paths = trace_photons(s, k_photons, 21);
    const ChainCheck c = check_chain(s, paths, Chain::RR);
    EXPECT_EQ(c.missing, 0u);
    EXPECT_GE(c.distinct_pairs, 100u);
    EXPECT_LT(c.counts.domain, c.counts.all / 4);
    // Both orders occur (light on both mirrors' front sides) and no self pair is a
    // candidate (the lists are the same triangles).
    for (const TrianglePair& p : c.candidates)
        EXPECT_NE(p.first, p.second);
    EXPECT_EQ(c.counts.distinct, c.counts.all - s.tris.size());
}

// §8.1 grazing light: the light 0.05 in front of mirror A's plane, so the light plane
// cuts the curved shading normals of many of A's triangles (lit on part of the triangle
// only); the `facing` stage must keep them.
TEST(PairCandidatesOracle, GrazingLightOnMirrorRR) {
    const PairScene s =
        make_scene("grazing mirrors",
                   {{grid_mirror(-1.0, 1.0, 8), PhotonMaterial::conductor, 1.0},
                    {grid_mirror(1.0, -1.0, 8), PhotonMaterial::conductor, 1.0}},
                   Vec3(-0.95, 2.9, 0.3), floor_receiver());
    const auto paths = trace_photons(s, k_photons, 22);
    const ChainCheck c = check_chain(s, paths, Chain::RR);
    EXPECT_EQ(c.missing, 0u);
    EXPECT_GE(c.distinct_pairs, 50u);
}

// Mirror A of 8 large triangles with strongly curved normals: the light's side changes
// within most of them, so photons leave triangles lit on part of their area only (the
// `facing` stage must keep a triangle lit anywhere on it, not only one lit everywhere).
TEST(PairCandidatesOracle, PartlyLitMirrorTrianglesRR) {
    const PairScene s =
        make_scene("partly lit mirror",
                   {{grid_mirror(-1.0, 1.0, 2, 0.6), PhotonMaterial::conductor, 1.0},
                    {grid_mirror(1.0, -1.0, 8), PhotonMaterial::conductor, 1.0}},
                   Vec3(-0.6, 2.4, 0.1), floor_receiver());
    const auto paths = trace_photons(s, k_photons, 23);
    const ChainCheck c = check_chain(s, paths, Chain::RR);
    EXPECT_EQ(c.missing, 0u);
    EXPECT_GE(c.distinct_pairs, 50u);
}

// Coarser options (no pieces, no receiver split, no domain stage) and one thread: still
// sound, never fewer candidates than the defaults, and the default result does not depend
// on the thread count.
TEST(PairCandidatesOracle, OptionsAndThreads) {
    const PairScene s = make_scene(
        "ball320 ior 1.50",
        {{load_mesh("ball320.obj", Vec3(0.0, 1.2, 0.0)), PhotonMaterial::dielectric, 1.5}},
        Vec3(0.3, 5.0, -0.4), floor_receiver());
    const auto paths = trace_photons(s, k_photons, 17);
    bounds::PairOptions one_thread;
    one_thread.threads = 1;
    const ChainCheck base = check_chain(s, paths, Chain::TT, one_thread);
    bounds::PairOptions two;
    two.threads = 2;
    const ChainCheck parallel = check_chain(s, paths, Chain::TT, two);
    EXPECT_EQ(base.candidates, parallel.candidates);
    EXPECT_EQ(base.counts.half_vector, parallel.counts.half_vector);
    bounds::PairOptions coarse;
    coarse.direction_depth = 0;
    coarse.receiver_depth = 0;
    coarse.domain_depth = 0;
    coarse.second_domain_depth = 0;
    const ChainCheck c = check_chain(s, paths, Chain::TT, coarse);
    EXPECT_EQ(base.missing, 0u);
    EXPECT_EQ(c.missing, 0u);
    EXPECT_GE(base.distinct_pairs, 100u);
    EXPECT_EQ(c.counts.domain, c.counts.half_vector);  // no domain stage
    EXPECT_GE(c.counts.direction, base.counts.direction);
    EXPECT_GE(c.counts.domain, base.counts.domain);
}

// R and T alone are not two-bounce chains: no pairs, zero counts.
TEST(PairCandidates, SingleBounceChainsGiveNothing) {
    const geometry::Mesh m = grid_mirror(0.0, 1.0, 2);
    std::vector<SpecularTriangle> tris;
    for (std::size_t t = 0; t < m.triangle_count(); ++t)
        tris.push_back(bounds::specular_triangle_of(m, t));
    const std::vector<double> ior(tris.size(), 1.5);
    PairStageCounts counts;
    counts.all = 7;
    for (Chain chain : {Chain::R, Chain::T}) {
        EXPECT_TRUE(bounds::candidate_pairs(chain, tris, ior, tris, ior, Vec3(1, 1, 0),
                                            floor_receiver(), &counts)
                        .empty());
        EXPECT_EQ(counts.all, 0u);
    }
}

TEST(PairCandidates, DescribeAndSum) {
    PairStageCounts a{10, 9, 8, 7, 6, 5, 4}, b{1, 1, 1, 1, 1, 1, 1};
    a += b;
    EXPECT_EQ(bounds::describe(a),
              "all 11, distinct 10, facing 9, direction 8, sides 7, half_vector 6, domain 5");
}

// §8.12: zero-area and non-finite triangles are skipped (no pair holds them, no NaN
// reaches a test), the others still pair up.
TEST(PairCandidates, DegenerateAndNonFiniteTrianglesSkipped) {
    const geometry::Mesh a = grid_mirror(-1.0, 1.0, 2), b = grid_mirror(1.0, -1.0, 2);
    std::vector<SpecularTriangle> tris;
    for (const geometry::Mesh* m : {&a, &b})
        for (std::size_t t = 0; t < m->triangle_count(); ++t)
            tris.push_back(bounds::specular_triangle_of(*m, t));
    const std::size_t good = tris.size();
    SpecularTriangle zero = tris[0];
    zero.e2 = 2.0 * zero.e1;  // collinear corners
    SpecularTriangle nan = tris[1];
    nan.p0.x = std::nan("");
    SpecularTriangle inf = tris[2];
    inf.e1.y = std::numeric_limits<double>::infinity();
    tris.insert(tris.end(), {zero, nan, inf});
    PairStageCounts counts;
    const auto pairs = bounds::candidate_pairs(Chain::RR, tris, {}, tris, {},
                                               Vec3(-0.3, 3.0, 0.2), floor_receiver(), &counts);
    EXPECT_FALSE(pairs.empty());
    for (const TrianglePair& p : pairs) {
        EXPECT_LT(p.first, good);
        EXPECT_LT(p.second, good);
    }
    EXPECT_LE(counts.facing, static_cast<std::uint64_t>(good * good));
}

// A glass sheet (one interface, normals up, y = 2) and a vertical mirror at x = 1.2
// facing -x: RT (mirror, then sheet) and TR (sheet, then mirror) both reach the floor.
TEST(PairCandidatesOracle, GlassSheetAndMirrorRTandTR) {
    geometry::Mesh mirror = grid_mirror(1.2, -1.0, 6);
    geometry::apply_transform(mirror, geometry::Transform::translate(Vec3(0.0, -0.5, 0.0)));
    geometry::apply_transform(mirror, geometry::Transform::scale(Vec3(1.0, 1.6, 1.5)));
    const PairScene s =
        make_scene("sheet + mirror",
                   {{testing::wavy_sheet(10, 0.08, 1.0, Vec3(0.0, 2.0, 0.0), 1.5),
                     PhotonMaterial::dielectric, 1.5},
                    {mirror, PhotonMaterial::conductor, 1.0}},
                   Vec3(0.5, 4.0, 0.1), floor_receiver());
    const auto paths = trace_photons(s, k_photons, 31);
    const ChainCheck rt = check_chain(s, paths, Chain::RT);
    EXPECT_EQ(rt.missing, 0u);
    EXPECT_GE(rt.distinct_pairs, 50u);
    const ChainCheck tr = check_chain(s, paths, Chain::TR);
    EXPECT_EQ(tr.missing, 0u);
    EXPECT_GE(tr.distinct_pairs, 50u);
}

// §8.14 two different objects: light through glass sheet A (y = 2.5) then sheet B (y = 1.5,
// ior 1.33), each one interface; the lists hold both sheets.
TEST(PairCandidatesOracle, TwoGlassSheetsTT) {
    const PairScene s = make_scene("two sheets",
                                   {{testing::wavy_sheet(8, 0.1, 1.0, Vec3(0.0, 2.5, 0.0), 1.0),
                                     PhotonMaterial::dielectric, 1.5},
                                    {testing::wavy_sheet(8, 0.1, 1.2, Vec3(0.1, 1.5, 0.0), 1.5),
                                     PhotonMaterial::dielectric, 1.33}},
                                   Vec3(0.2, 4.5, -0.3), floor_receiver());
    const auto paths = trace_photons(s, k_photons, 51);
    const ChainCheck c = check_chain(s, paths, Chain::TT);
    EXPECT_EQ(c.missing, 0u);
    EXPECT_GE(c.distinct_pairs, 100u);
    // Every traced pair goes from sheet A (the first 128 triangles) to sheet B.
    std::size_t cross = 0;
    for (const TrianglePair& p : c.candidates)
        cross += p.first < 128 && p.second >= 128;
    EXPECT_GE(cross, c.distinct_pairs);
}

// A glass prism (§8.7): entry on one facet, exit through the adjacent one (shared edge).
TEST(PairCandidatesOracle, PrismAdjacentFacetsTT) {
    // Equilateral prism (apex 60 degrees) along z, apex up; flat outward normals per
    // face. Light lower left near minimum deviation; receiver: the wall x = 3 facing -x.
    const Vec3 a(-0.8, 1.0, -1.0), b(0.8, 1.0, -1.0), c(0.0, 1.0 + 0.8 * std::sqrt(3.0), -1.0);
    const Vec3 dz(0.0, 0.0, 2.0);
    std::vector<testing::SpecularTriangle> tris;
    auto quad = [&](const Vec3& p, const Vec3& q) {  // side face p -> q, extruded along z
        const Vec3 n = glm::normalize(glm::cross(dz, q - p));
        testing::SpecularTriangle t1{{p, q, q + dz}, {n, n, n}},
            t2{{p, q + dz, p + dz}, {n, n, n}};
        for (auto* t : {&t1, &t2})
            if (glm::dot(t->geometric_normal(), n) < 0.0)
                std::swap(t->p[1], t->p[2]);
        tris.push_back(t1);
        tris.push_back(t2);
    };
    quad(a, c);  // left facet
    quad(c, b);  // right facet
    quad(b, a);  // bottom
    const Vec3 n_back(0, 0, -1), n_front(0, 0, 1);
    tris.push_back({{a, c, b}, {n_back, n_back, n_back}});
    tris.push_back({{a + dz, b + dz, c + dz}, {n_front, n_front, n_front}});
    const PairScene s = make_scene(
        "prism",
        {{testing::mesh_from_triangles(tris, "prism"), PhotonMaterial::dielectric, 1.5}},
        Vec3(-3.0, 0.9, 0.1),
        geometry::Receiver{Vec3(3.0, -2.0, -3.0), Vec3(0.0, 0.0, 6.0), Vec3(0.0, 6.0, 0.0)});
    const auto paths = trace_photons(s, k_photons, 41);
    const ChainCheck check = check_chain(s, paths, Chain::TT);
    EXPECT_EQ(check.missing, 0u);
    // Left facet (0, 1) into the right facet (2, 3) or the bottom (4, 5): adjacent pairs.
    std::size_t adjacent = 0;
    for (const TrianglePair& p : check.candidates)
        adjacent += p.first <= 1 && p.second >= 2 && p.second <= 5;
    EXPECT_GE(adjacent, 2u);
    EXPECT_GE(check.distinct_pairs, 2u);
}

}  // namespace
}  // namespace caustics
