// SPDX-License-Identifier: Apache-2.0
// Seeded random two-vertex configurations (two_vertex_cases.h).
#include "tests/support/two_vertex_cases.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

namespace caustics::testing {
namespace {

using Uni = std::uniform_real_distribution<Real>;

Vec3 random_unit(std::mt19937_64& rng) {
    std::normal_distribution<Real> g(0.0, 1.0);
    for (;;) {
        const Vec3 v(g(rng), g(rng), g(rng));
        const Real len = glm::length(v);
        if (len > 1e-3)
            return v / len;
    }
}

// A unit vector within max_deg of axis (uniform angle, uniform azimuth).
Vec3 within_cone(std::mt19937_64& rng, const Vec3& axis, Real max_deg) {
    Vec3 t = glm::cross(axis, random_unit(rng));
    while (glm::length(t) < 1e-3)
        t = glm::cross(axis, random_unit(rng));
    t = glm::normalize(t);
    const Real a = Uni(0.0, max_deg * std::numbers::pi / 180.0)(rng);
    return std::cos(a) * axis + std::sin(a) * t;
}

// A triangle around `center` in the plane with unit normal `face` (winding along it),
// corners at angles ~120 deg apart, radius in [0.4, 1.2] * size; shading normals within
// max_deg of `face`.
SpecularTriangle random_triangle(std::mt19937_64& rng, const Vec3& center, const Vec3& face,
                                 Real size, Real max_deg, Real spread_deg) {
    const Real spread = std::min(spread_deg, max_deg);
    const Vec3 tilt = within_cone(rng, face, max_deg - spread);
    Vec3 a = glm::cross(face, random_unit(rng));
    while (glm::length(a) < 1e-3)
        a = glm::cross(face, random_unit(rng));
    a = glm::normalize(a);
    const Vec3 b = glm::cross(face, a);
    SpecularTriangle t;
    for (int k = 0; k < 3; ++k) {
        const Real ang = 2.0 * std::numbers::pi * k / 3.0 + Uni(-0.6, 0.6)(rng);
        const Real rad = size * Uni(0.4, 1.2)(rng);
        t.p[static_cast<std::size_t>(k)] =
            center + rad * (std::cos(ang) * a + std::sin(ang) * b);
        t.n[static_cast<std::size_t>(k)] = within_cone(rng, tilt, spread);
    }
    return t;
}

// Propagation direction after vertex v for unit incident d at normal n (unnormalized);
// false on TIR or a wrong-side reflection.
bool scatter_dir(const OracleVertex& v, const Vec3& n, const Vec3& d, Vec3& out) {
    const Vec3 nh = glm::normalize(n);
    const bool entering = glm::dot(nh, d) < 0.0;
    if (v.event == SpecularEvent::reflection) {
        out = glm::reflect(d, nh);
        return entering;
    }
    const Vec3 m = entering ? nh : -nh;
    const Real eta = entering ? 1.0 / v.ior : v.ior;
    const Real c = -glm::dot(m, d);
    if (1.0 - eta * eta * (1.0 - c * c) < 0.0)
        return false;
    out = glm::normalize(glm::refract(d, m, eta));
    return true;
}

}  // namespace

const char* two_chain_name(TwoChain c) {
    switch (c) {
    case TwoChain::RR: return "RR";
    case TwoChain::RT: return "RT";
    case TwoChain::TR: return "TR";
    case TwoChain::TT: return "TT";
    }
    return "?";
}

SpecularEvent first_event(TwoChain c) {
    return c == TwoChain::RR || c == TwoChain::RT ? SpecularEvent::reflection
                                                  : SpecularEvent::refraction;
}
SpecularEvent second_event(TwoChain c) {
    return c == TwoChain::RR || c == TwoChain::TR ? SpecularEvent::reflection
                                                  : SpecularEvent::refraction;
}

bounds::SpecularTriangle to_solver(const SpecularTriangle& t) {
    return {t.p[0], t.p[1] - t.p[0], t.p[2] - t.p[0], t.n[0], t.n[1] - t.n[0], t.n[2] - t.n[0]};
}

solve::ChainVertex to_solver(const OracleVertex& v) {
    return {to_solver(v.tri),
            v.event == SpecularEvent::reflection ? solve::Event::reflection
                                                 : solve::Event::refraction,
            v.ior};
}

bool random_two_vertex_setup(std::mt19937_64& rng, TwoChain c, Real ior, TwoVertexSetup& setup,
                             Real& u1, Real& v1, Real max_normal_deg, Real corner_spread_deg) {
    setup = TwoVertexSetup{};
    setup.first.event = first_event(c);
    setup.second.event = second_event(c);
    setup.first.ior = setup.second.ior = ior;
    const Vec3 f1 = random_unit(rng);
    setup.first.tri =
        random_triangle(rng, Vec3(0.0), f1, 0.3, max_normal_deg, corner_spread_deg);
    // The light: in front for R; either side for T (entering or leaving).
    const bool front1 = setup.first.event == SpecularEvent::reflection || Uni(0, 1)(rng) < 0.5;
    setup.light = Uni(2.0, 5.0)(rng) * within_cone(rng, front1 ? f1 : -f1, 75.0);
    u1 = Uni(0.0, 1.0)(rng);
    v1 = Uni(0.0, 1.0)(rng);
    if (u1 + v1 > 1.0) {
        u1 = 1.0 - u1;
        v1 = 1.0 - v1;
    }
    const Vec3 x1 = setup.first.tri.point(u1, v1);
    Vec3 d1;
    if (!scatter_dir(setup.first, setup.first.tri.shading_normal(u1, v1),
                     glm::normalize(x1 - setup.light), d1))
        return false;
    // T2 across the ray; its plane within 70 deg of facing d1 (either side for T).
    const Vec3 x2 = x1 + Uni(0.6, 2.5)(rng) * d1;
    const bool front2 = setup.second.event == SpecularEvent::reflection || Uni(0, 1)(rng) < 0.5;
    const Vec3 f2 = within_cone(rng, front2 ? -d1 : d1, 70.0);
    setup.second.tri =
        random_triangle(rng, x2, f2, Uni(0.15, 0.5)(rng), max_normal_deg, corner_spread_deg);
    const geometry::Receiver t2_frame{setup.second.tri.p[0],
                                      setup.second.tri.p[1] - setup.second.tri.p[0],
                                      setup.second.tri.p[2] - setup.second.tri.p[0]};
    const Vec2 b2 = t2_frame.uv_of(x2);
    Vec3 d2;
    if (!scatter_dir(setup.second, setup.second.tri.shading_normal(b2.x, b2.y), d1, d2))
        return false;
    // Receiver across the outgoing ray, facing it, x3 somewhere inside.
    const Vec3 x3 = x2 + Uni(1.0, 3.0)(rng) * d2;
    const Vec3 nr = within_cone(rng, -d2, 60.0);
    Vec3 eu = glm::cross(nr, random_unit(rng));
    while (glm::length(eu) < 1e-3)
        eu = glm::cross(nr, random_unit(rng));
    eu = glm::normalize(eu);
    const Vec3 ev = glm::cross(nr, eu);
    const Real su = Uni(2.0, 6.0)(rng), sv = Uni(2.0, 6.0)(rng);
    setup.receiver.edge_u = su * eu;
    setup.receiver.edge_v = sv * ev;
    setup.receiver.origin = x3 - Uni(0.2, 0.8)(rng) * setup.receiver.edge_u -
                            Uni(0.2, 0.8)(rng) * setup.receiver.edge_v;
    const auto hit = extend_two_vertex(setup, u1, v1);
    return hit && hit->admissible;
}

}  // namespace caustics::testing
