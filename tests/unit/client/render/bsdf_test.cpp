// SPDX-License-Identifier: Apache-2.0
// Fresnel and specular directions against closed forms: normal incidence, Brewster's
// angle, grazing incidence, Snell's law, total internal reflection, and the conductor
// formula's k = 0 limit (the dielectric one).
#include "client/render/bsdf.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <glm/geometric.hpp>

namespace caustics::render {
namespace {

TEST(Fresnel, ConductorNormalIncidenceMatchesClosedForm) {
    const Vec3 eta{0.143, 0.375, 1.442}, k{3.982, 2.385, 1.603};
    const Spectrum f = fresnel_conductor(1.0, eta, k);
    for (int c = 0; c < 3; ++c) {
        const double expected = ((eta[c] - 1) * (eta[c] - 1) + k[c] * k[c]) /
                                ((eta[c] + 1) * (eta[c] + 1) + k[c] * k[c]);
        EXPECT_NEAR(f[c], expected, 1e-14);
    }
    // ALGORITHM-render §1: Au at normal incidence is about (0.967, 0.801, 0.325) (its
    // eta differs from the scene's in the third digit, hence the 3e-3).
    EXPECT_NEAR(f[0], 0.967, 3e-3);
    EXPECT_NEAR(f[1], 0.801, 3e-3);
    EXPECT_NEAR(f[2], 0.325, 3e-3);
}

TEST(Fresnel, ConductorWithoutAbsorptionIsDielectric) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> cos_d(0.0, 1.0), eta_d(1.05, 3.0);
    for (int trial = 0; trial < 200; ++trial) {
        const double cos_i = cos_d(rng), eta = eta_d(rng);
        const Spectrum f = fresnel_conductor(cos_i, Vec3(eta), Vec3(0.0));
        EXPECT_NEAR(f[0], fresnel_dielectric(cos_i, eta), 1e-12) << cos_i << " " << eta;
    }
}

TEST(Fresnel, DielectricClosedForms) {
    const double eta = 1.5;
    EXPECT_NEAR(fresnel_dielectric(1.0, eta), 0.04, 1e-14);  // ((eta-1)/(eta+1))^2
    // Brewster: tan(theta_B) = eta, r_par = 0, so R = r_perp^2 / 2.
    const double theta_b = std::atan(eta);
    const double cos_i = std::cos(theta_b), cos_t = std::sin(theta_b);
    const double r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    EXPECT_NEAR(fresnel_dielectric(cos_i, eta), 0.5 * r_perp * r_perp, 1e-14);
    EXPECT_NEAR(fresnel_dielectric(0.0, eta), 1.0, 1e-14);  // grazing
    // From inside: total internal reflection past the critical angle asin(1/eta).
    const double critical_cos = std::cos(std::asin(1.0 / eta));
    EXPECT_EQ(fresnel_dielectric(critical_cos - 1e-6, 1.0 / eta), 1.0);
    EXPECT_LT(fresnel_dielectric(critical_cos + 1e-3, 1.0 / eta), 1.0);
    // Reciprocity: the same interface seen from both sides reflects equally.
    const double cos_inside = std::sqrt(1.0 - (1.0 - 0.6 * 0.6) / (eta * eta));
    EXPECT_NEAR(fresnel_dielectric(0.6, eta), fresnel_dielectric(cos_inside, 1.0 / eta),
                1e-14);
}

TEST(SpecularDirections, ReflectAndRefractObeyTheLaws) {
    std::mt19937_64 rng(11);
    std::normal_distribution<double> g;
    for (int trial = 0; trial < 500; ++trial) {
        const Vec3 n = glm::normalize(Vec3(g(rng), g(rng), g(rng)));
        Vec3 w = glm::normalize(Vec3(g(rng), g(rng), g(rng)));
        if (glm::dot(w, n) < 0) w = -w;
        const Vec3 r = reflect(w, n);
        EXPECT_NEAR(glm::length(r), 1.0, 1e-12);
        EXPECT_NEAR(glm::dot(r, n), glm::dot(w, n), 1e-12);
        EXPECT_NEAR(glm::dot(glm::cross(w + r, n), glm::cross(w + r, n)), 0.0, 1e-20);
        const double eta = trial % 2 ? 1.5 : 1.0 / 1.5;
        const auto t = refract(w, n, eta);
        const double sin_i = glm::length(glm::cross(w, n));
        if (sin_i / eta >= 1.0) {
            EXPECT_FALSE(t.has_value());
            continue;
        }
        ASSERT_TRUE(t.has_value());
        EXPECT_NEAR(glm::length(*t), 1.0, 1e-12);
        EXPECT_LT(glm::dot(*t, n), 0.0);  // crosses to the other side
        EXPECT_NEAR(glm::length(glm::cross(*t, n)) * eta, sin_i, 1e-12);  // Snell
        EXPECT_NEAR(glm::dot(glm::cross(w, n), *t), 0.0, 1e-12);  // plane of incidence
    }
}

}  // namespace
}  // namespace caustics::render
