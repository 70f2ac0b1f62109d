// SPDX-License-Identifier: Apache-2.0
// Seeded random polynomials shared by the math property tests.
#pragma once

#include <cmath>
#include <random>

#include "common/math/polynomial.h"

namespace caustics::math::testing {

// Random polynomial in nv variables: degrees up to max_deg per variable; coefficients of
// random sign spanning 10^[-spread, spread]; about 20% of them exactly zero.
inline Polynomial random_polynomial(std::mt19937_64& rng, int nv, int max_deg,
                                    double spread = 3.0) {
    std::uniform_int_distribution<int> deg(0, max_deg);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Degrees d{};
    for (int v = 0; v < nv; ++v) d[v] = deg(rng);
    Polynomial p(nv, d);
    for (double& c : p.coefficients())
        c = u(rng) < 0.2
                ? 0.0
                : (u(rng) < 0.5 ? -1 : 1) * std::pow(10.0, spread * (2 * u(rng) - 1));
    return p;
}

}  // namespace caustics::math::testing
