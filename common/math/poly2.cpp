// SPDX-License-Identifier: Apache-2.0
#include "common/math/poly2.h"

namespace caustics::math::detail {

struct PolynomialAccess {
    static double& error(Polynomial& p) { return p.m_error_bound; }
};

P2 p2_from(const Polynomial& p) {
    CAUSTICS_CHECK(p.num_vars() == 2);
    P2 r;
    r.ds = p.degree(0);
    r.dt = p.degree(1);
    CAUSTICS_CHECK(r.ds <= k_p2_max_degree && r.dt <= k_p2_max_degree);
    const auto c = p.coefficients();
    std::memcpy(r.c, c.data(), c.size() * sizeof(double));
    r.err = p.error_bound();
    return r;
}

Polynomial p2_to(const P2& p) {
    Degrees d{};
    d[0] = p.ds;
    d[1] = p.dt;
    Polynomial r(2, d);
    std::memcpy(r.coefficients().data(), p.c, static_cast<std::size_t>(p.size()) * sizeof(double));
    PolynomialAccess::error(r) = p.err;
    return r;
}

}  // namespace caustics::math::detail
