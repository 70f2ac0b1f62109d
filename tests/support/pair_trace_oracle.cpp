// SPDX-License-Identifier: Apache-2.0
#include "tests/support/pair_trace_oracle.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace caustics::testing {
namespace {

struct Scatter {
    Vec3 out{0.0};
    bool entering = true;
    bool side_ok = true;
};

// Reflect or refract the unit direction d at a point with shading normal n and
// geometric normal g.
std::optional<Scatter> scatter(const Vec3& d, const Vec3& n, const Vec3& g,
                               SpecularEvent event, Real ior) {
    const Real len = glm::length(n);
    if (!(len > 0.0) || !std::isfinite(len))
        return std::nullopt;
    const Vec3 nh = n / len;
    const Real cos_n = glm::dot(nh, d);
    Scatter s;
    s.entering = glm::dot(n, d) < 0.0;
    if (event == SpecularEvent::reflection) {
        s.out = d - 2.0 * cos_n * nh;
        s.side_ok = s.entering && glm::dot(g, d) * glm::dot(g, n) < 0.0;
        return s;
    }
    const Vec3 m = s.entering ? nh : -nh;
    const Real c = s.entering ? -cos_n : cos_n;
    const Real eta = s.entering ? 1.0 / ior : ior;
    const Real k = 1.0 - eta * eta * (1.0 - c * c);
    if (!(k >= 0.0))
        return std::nullopt;
    s.out = glm::normalize(eta * d + (eta * c - std::sqrt(k)) * m);
    return s;
}

// Barycentrics (u, v) of a point p of the plane p0 + u e1 + v e2 (least squares).
void barycentric(const SpecularTriangle& t, const Vec3& p, Real* u, Real* v) {
    const geometry::Receiver plane{t.p[0], t.p[1] - t.p[0], t.p[2] - t.p[0]};
    const Vec2 uv = plane.uv_of(p);
    *u = uv.x;
    *v = uv.y;
}

}  // namespace

std::optional<PairHit> trace_pair(const SpecularTriangle& t1, const SpecularTriangle& t2,
                                  Real u1, Real v1, const PairOracleSetup& setup) {
    PairHit h;
    h.x1 = t1.point(u1, v1);
    const Vec3 to_x1 = h.x1 - setup.light;
    h.r = glm::length(to_x1);
    if (!(h.r > 0.0))
        return std::nullopt;
    h.d0 = to_x1 / h.r;
    const auto s1 = scatter(h.d0, t1.shading_normal(u1, v1), t1.geometric_normal(),
                            setup.first, setup.ior1);
    if (!s1)
        return std::nullopt;
    h.d1 = glm::normalize(s1->out);
    h.entering1 = s1->entering;
    const Vec3 g2 = t2.geometric_normal();
    const Real k2 = glm::dot(g2, h.d1);
    if (!(std::fabs(k2) > 0.0))
        return std::nullopt;
    h.tau1 = glm::dot(g2, t2.p[0] - h.x1) / k2;
    h.x2 = h.x1 + h.tau1 * h.d1;
    barycentric(t2, h.x2, &h.u2, &h.v2);
    const auto s2 = scatter(h.d1, t2.shading_normal(h.u2, h.v2), g2, setup.second,
                            setup.ior2);
    if (!s2)
        return std::nullopt;
    h.d2 = glm::normalize(s2->out);
    h.entering2 = s2->entering;
    const geometry::Receiver& rc = setup.receiver;
    const Vec3 gr = rc.scaled_normal();
    const Real k3 = glm::dot(gr, h.d2);
    if (!(std::fabs(k3) > 0.0))
        return std::nullopt;
    h.tau2 = glm::dot(gr, rc.origin - h.x2) / k3;
    h.x3 = h.x2 + h.tau2 * h.d2;
    const Vec2 uv3 = rc.uv_of(h.x3);
    h.u3 = uv3.x;
    h.v3 = uv3.y;
    if (!std::isfinite(h.u3) || !std::isfinite(h.v3) || !std::isfinite(h.u2) ||
        !std::isfinite(h.v2))
        return std::nullopt;
    h.side_ok = s1->side_ok && s2->side_ok;
    h.admissible = h.side_ok && h.tau1 > 0.0 && h.tau2 > 0.0 && h.u2 >= 0.0 &&
                   h.v2 >= 0.0 && h.u2 + h.v2 <= 1.0 && h.u3 >= 0.0 && h.u3 <= 1.0 &&
                   h.v3 >= 0.0 && h.v3 <= 1.0;
    return h;
}

IrradianceEstimate pair_irradiance_fd(const SpecularTriangle& t1, const SpecularTriangle& t2,
                                      Real u1, Real v1, const PairOracleSetup& setup,
                                      Real step) {
    IrradianceEstimate out;
    const auto centre = trace_pair(t1, t2, u1, v1, setup);
    const Vec3 g1 = t1.geometric_normal();
    const Real g_len = glm::length(g1);
    if (!centre || !(g_len > 0.0))
        return out;
    const Real flux = std::fabs(glm::dot(g1, centre->d0)) / g_len /
                      (centre->r * centre->r) * g_len;
    // dx3/du, dx3/dv by central differences at step h; false if undefined or sides change.
    auto derivatives = [&](Real h, Vec3* du, Vec3* dv) {
        const Real offs[4][2] = {{h, 0}, {-h, 0}, {0, h}, {0, -h}};
        Vec3 x[4];
        for (int k = 0; k < 4; ++k) {
            const auto p = trace_pair(t1, t2, u1 + offs[k][0], v1 + offs[k][1], setup);
            if (!p || p->entering1 != centre->entering1 ||
                p->entering2 != centre->entering2)
                return false;
            x[k] = p->x3;
        }
        *du = (x[0] - x[1]) / (2.0 * h);
        *dv = (x[2] - x[3]) / (2.0 * h);
        return true;
    };
    Vec3 du1, dv1, du2, dv2;
    if (!derivatives(step, &du1, &dv1) || !derivatives(step * 0.5, &du2, &dv2))
        return out;
    const Vec3 du_r = (4.0 * du2 - du1) / 3.0, dv_r = (4.0 * dv2 - dv1) / 3.0;
    const Real a1 = glm::length(glm::cross(du1, dv1));
    const Real a2 = glm::length(glm::cross(du2, dv2));
    const Real ar = glm::length(glm::cross(du_r, dv_r));
    if (!(a1 > 0.0) || !(a2 > 0.0) || !(ar > 0.0) || !std::isfinite(ar))
        return out;
    const Real e1 = flux / a1, e2 = flux / a2, er = flux / ar;
    out.value = er;
    out.error = std::fabs(er - e2) + 1e-12 * er;
    const Real lo = std::min({e1, e2, er}), hi = std::max({e1, e2, er});
    out.discrepancy = (hi - lo) / lo;
    out.reliable = out.discrepancy <= 0.01;
    return out;
}

}  // namespace caustics::testing
