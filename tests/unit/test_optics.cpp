// The reflection, refraction and Fresnel functions the whitted shader runs (shaders/shared/optics.h)
// against the seed lecture's equations (shared/seed/lecture-11-ray-tracing.md), evaluated here in double.
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "shared/optics.h"

namespace rs {
namespace {

glm::dvec3 d(glm::vec3 v) { return glm::dvec3(v); }

glm::vec3 random_unit(std::mt19937& gen)
{
    std::normal_distribution<float> n;
    for (;;) {
        glm::vec3 v(n(gen), n(gen), n(gen));
        if (glm::length(v) > 1e-3f)
            return glm::normalize(v);
    }
}

TEST(Optics, MirrorDirectionIsTheLecturesFormula)
{
    std::mt19937 gen(1);
    for (int i = 0; i < 1000; ++i) {
        glm::vec3 v = random_unit(gen), n = random_unit(gen);
        glm::vec3 r = gpu::mirror_direction(v, n);
        // v' = v - 2 (v.n) n, in double.
        glm::dvec3 expected = d(v) - 2.0 * glm::dot(d(v), d(n)) * d(n);
        EXPECT_NEAR(glm::length(d(r) - expected), 0.0, 1e-6);
        // Its properties: unit, angle of reflection equal to the angle of incidence, coplanar with v and n.
        EXPECT_NEAR(glm::length(r), 1.0f, 1e-6f);
        EXPECT_NEAR(glm::dot(r, n), -glm::dot(v, n), 1e-6f);
        EXPECT_NEAR(glm::dot(glm::cross(v, n), r), 0.0f, 1e-5f);
    }
}

// The lecture writes v' = (eta1/eta2) ([sqrt((n.v)^2 + (eta2/eta1)^2 - 1) - n.v] n + v) with the normal on
// the far side (n.v > 0); its existence condition (n.v)^2 > 1 - (eta2/eta1)^2 is the radicand's sign.
TEST(Optics, RefractionIsTheLecturesFormulaAndObeysSnellsLaw)
{
    std::mt19937 gen(2);
    const double pairs[][2] = {{1.0, 1.5}, {1.5, 1.0}, {1.33, 1.6}, {1.6, 1.33}, {1.0, 2.4}, {1.0, 1.0}};
    int refracted = 0, total = 0;
    for (const auto& pair : pairs) {
        for (int i = 0; i < 500; ++i) {
            glm::vec3 n = random_unit(gen), v = random_unit(gen);
            if (glm::dot(n, v) < 0.0f)
                v = -v;
            const double eta1 = pair[0], eta2 = pair[1];
            const double nv = glm::dot(d(n), d(v));
            const double radicand = nv * nv + (eta2 / eta1) * (eta2 / eta1) - 1.0;
            // NaN until refract_direction writes it: a refraction reported but not written fails every check.
            glm::vec3 t(std::numeric_limits<float>::quiet_NaN());
            bool ok = gpu::refract_direction(v, n, float(eta1), float(eta2), t);
            if (std::abs(radicand) < 1e-5)
                continue; // at the critical angle float and double may disagree
            ++total;
            ASSERT_EQ(ok, radicand > 0.0) << "eta " << eta1 << " -> " << eta2 << ", n.v " << nv;
            if (!ok)
                continue;
            ++refracted;
            glm::dvec3 expected = (eta1 / eta2) * ((std::sqrt(radicand) - nv) * d(n) + d(v));
            EXPECT_NEAR(glm::length(d(t) - expected), 0.0, 2e-5);
            EXPECT_NEAR(glm::length(t), 1.0f, 2e-5f);
            // Snell: eta1 sin(phi1) = eta2 sin(phi2), both sines as |direction x normal|.
            EXPECT_NEAR(eta1 * glm::length(glm::cross(d(v), d(n))), eta2 * glm::length(glm::cross(d(t), d(n))), 2e-5);
            EXPECT_GE(glm::dot(t, n), 0.0f) << "the refracted ray continues into the second medium";
            EXPECT_NEAR(glm::dot(glm::cross(v, n), t), 0.0f, 2e-5f) << "coplanar with v and n";
        }
    }
    EXPECT_GT(refracted, 1000);
    EXPECT_GT(total - refracted, 100) << "some directions must be totally internally reflected";
}

TEST(Optics, JustUnderTheCriticalAngleRefractsJustOverReflectsTotally)
{
    // Glass to air: sin(theta_c) = 1 / 1.5, theta_c = 41.81 degrees.
    const double critical = std::asin(1.0 / 1.5);
    const glm::vec3 n(0.0f, 0.0f, 1.0f); // on the far side, along the ray
    for (double delta : {1e-3, 1e-2}) {
        glm::vec3 under(float(std::sin(critical - delta)), 0.0f, float(std::cos(critical - delta)));
        glm::vec3 over(float(std::sin(critical + delta)), 0.0f, float(std::cos(critical + delta)));
        glm::vec3 t(std::numeric_limits<float>::quiet_NaN()); // as above: unwritten fails
        ASSERT_TRUE(gpu::refract_direction(under, n, 1.5f, 1.0f, t)) << delta;
        // Just under the critical angle the refracted ray nearly grazes the surface: phi2 close to 90 degrees.
        const double sin_phi2 = 1.5 * std::sin(critical - delta);
        EXPECT_NEAR(t.x, sin_phi2, 1e-4) << delta;
        EXPECT_GT(std::asin(std::min(1.0, double(t.x))), glm::radians(80.0)) << delta;
        EXPECT_FALSE(gpu::refract_direction(over, n, 1.5f, 1.0f, t)) << delta;
        // From the other side (air to glass) every angle refracts.
        EXPECT_TRUE(gpu::refract_direction(over, n, 1.0f, 1.5f, t)) << delta;
    }
}

TEST(Optics, SchlickAtZeroAndNinetyDegrees)
{
    for (float f0 : {0.0f, 0.04f, 0.5f, 0.8f, 1.0f}) {
        EXPECT_FLOAT_EQ(gpu::schlick_fresnel(f0, 1.0f), f0) << "normal incidence: F(0) = F0";
        EXPECT_FLOAT_EQ(gpu::schlick_fresnel(f0, 0.0f), 1.0f) << "grazing incidence: F(90) = 1";
        // In between: F0 + (1 - F0) (1 - cos)^5, e.g. 60 degrees.
        EXPECT_NEAR(gpu::schlick_fresnel(f0, 0.5f), f0 + (1.0f - f0) / 32.0f, 1e-6f);
    }
    EXPECT_NEAR(gpu::fresnel_f0(1.0f, 1.5f), 0.04f, 1e-7f);
    EXPECT_FLOAT_EQ(gpu::fresnel_f0(1.5f, 1.0f), gpu::fresnel_f0(1.0f, 1.5f));
    EXPECT_FLOAT_EQ(gpu::fresnel_f0(1.33f, 1.33f), 0.0f);
}

} // namespace
} // namespace rs
