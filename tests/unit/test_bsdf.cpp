// The path tracer's BSDF (shaders/shared/bsdf.h, the code the shaders run) checked on the CPU:
//  * goodness of fit: directions drawn by bsdf_sample are distributed as bsdf_pdf says (Pearson's
//    chi-square over a grid of the sphere, the expected counts integrated from bsdf_pdf), the way Mitsuba
//    and pbrt test their BSDFs;
//  * the estimator bsdf_sample returns (its weight) averages to the directional albedo that bsdf_eval
//    gives by quadrature, and delta lobes weigh what the Fresnel equations say;
//  * reciprocity of bsdf_eval (the generalised form with the eta^2 factor across a refracting interface);
//  * energy conservation: no configuration reflects and transmits more than it receives, and white
//    lossless ones (Lambertian, mirror, smooth glass) exactly all of it;
//  * KHR_materials_clearcoat: the same fit, albedo and energy checks for coated materials, the coat written
//    out from the extension's formula, a smooth coat over a white Lambertian base returns exactly
//    everything, and the coat lobe is reciprocal once its view-dependent Fresnel weight (which makes the
//    extension's coated BSDF non-reciprocal by definition) is divided out.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "shared/bsdf.h"

namespace rs {
namespace {

using gpu::Bsdf;
using gpu::BsdfSample;
using glm::vec3;

constexpr double pi = 3.14159265358979323846;

struct MaterialSpec {
    const char* name;
    vec3 base_color{1.0f};
    float metallic = 0.0f;
    float roughness = 1.0f;
    float specular = 1.0f;
    vec3 specular_color{1.0f};
    float transmission = 0.0f;
    float ior = 1.5f;
    bool thin = false;
    float clearcoat = 0.0f;           // KHR_materials_clearcoat factor
    float clearcoat_roughness = 0.0f;
    vec3 coat_normal{0.0f, 0.0f, 1.0f}; // local; normalised by make()
};

MaterialSpec coated(MaterialSpec base, float clearcoat, float roughness, vec3 coat_normal = vec3(0.0f, 0.0f, 1.0f))
{
    base.clearcoat = clearcoat;
    base.clearcoat_roughness = roughness;
    base.coat_normal = coat_normal;
    return base;
}

Bsdf make(const MaterialSpec& s, bool front_face = true)
{
    gpu::Material m{};
    m.base_color = glm::vec4(s.base_color, 1.0f);
    m.pbr = glm::vec4(s.metallic, s.roughness, s.specular, s.transmission);
    m.specular_color = glm::vec4(s.specular_color, -1.0f);
    m.transmission = glm::vec4(0.0f, 0.0f, 0.0f, s.ior);
    m.flags = glm::uvec4(s.thin ? gpu::RS_MATERIAL_THIN_WALLED : 0u, 0u, 0u, 0u);
    m.clearcoat = glm::vec4(s.clearcoat, s.clearcoat_roughness, 0.0f, 0.0f);
    Bsdf b = gpu::make_bsdf(m, front_face);
    b.coat_normal = glm::normalize(s.coat_normal);
    return b;
}

vec3 direction(float theta, float phi)
{
    return vec3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
}

struct Uniform {
    std::mt19937 engine;
    std::uniform_real_distribution<float> dist{0.0f, 1.0f};
    explicit Uniform(unsigned seed) : engine(seed) {}
    float operator()()
    {
        float u = dist(engine);
        return u < 1.0f ? u : std::nextafter(1.0f, 0.0f);
    }
    vec3 three() { return vec3((*this)(), (*this)(), (*this)()); }
};

// Upper tail of the chi-square distribution with k degrees of freedom, by the Wilson-Hilferty normal
// approximation of (X / k)^(1/3) (accurate to a few percent of p for k >= 10, far finer than needed here).
double chi2_upper_tail(double x, double k)
{
    double z = (std::cbrt(x / k) - (1.0 - 2.0 / (9.0 * k))) / std::sqrt(2.0 / (9.0 * k));
    return 0.5 * std::erfc(z / std::sqrt(2.0));
}

// The significance of each of the chi-square tests below, so that a correct implementation fails one of
// them with probability 1% in all (Sidak's correction).
constexpr int chi2_test_count = 28;
double per_test_significance() { return 1.0 - std::pow(1.0 - 0.01, 1.0 / chi2_test_count); }

struct FitResult {
    double p_value = 0.0;
    double chi2 = 0.0;
    int dof = 0;
    double sampled_fraction = 0.0;   // of samples from non-delta lobes
    double pdf_integral = 0.0;       // of bsdf_pdf over the sphere
};

// Pearson's chi-square of sampled directions against bsdf_pdf on a theta x phi grid of the whole sphere.
// Samples that end the path are a cell of their own, expected with the probability bsdf_pdf leaves over.
FitResult goodness_of_fit(const Bsdf& b, vec3 wo, unsigned seed, int samples = 200000)
{
    const int n_theta = 24, n_phi = 48, sub = 20;
    std::vector<double> observed(n_theta * n_phi + 1, 0.0), expected(n_theta * n_phi + 1, 0.0);
    Uniform u(seed);
    int non_delta = 0;
    for (int i = 0; i < samples; ++i) {
        BsdfSample s;
        if (!gpu::bsdf_sample(b, wo, u.three(), s) || s.delta) {
            observed.back() += 1.0;
            continue;
        }
        ++non_delta;
        double theta = std::acos(std::clamp(double(s.wi.z), -1.0, 1.0));
        double phi = std::atan2(double(s.wi.y), double(s.wi.x));
        if (phi < 0.0)
            phi += 2.0 * pi;
        int it = std::min(n_theta - 1, int(theta / pi * n_theta));
        int ip = std::min(n_phi - 1, int(phi / (2.0 * pi) * n_phi));
        observed[it * n_phi + ip] += 1.0;
    }
    double integral = 0.0;
    for (int it = 0; it < n_theta; ++it)
        for (int ip = 0; ip < n_phi; ++ip) {
            double sum = 0.0;
            for (int a = 0; a < sub; ++a)
                for (int c = 0; c < sub; ++c) {
                    double theta = (it + (a + 0.5) / sub) * pi / n_theta;
                    double phi = (ip + (c + 0.5) / sub) * 2.0 * pi / n_phi;
                    sum += gpu::bsdf_pdf(b, wo, direction(float(theta), float(phi))) * std::sin(theta);
                }
            double cell = sum * (pi / n_theta / sub) * (2.0 * pi / n_phi / sub);
            expected[it * n_phi + ip] = cell * samples;
            integral += cell;
        }
    expected.back() = std::max(0.0, 1.0 - integral) * samples;

    // Cells expecting fewer than 5 samples are pooled, as the chi-square approximation requires.
    double chi2 = 0.0, pooled_obs = 0.0, pooled_exp = 0.0;
    int cells = 0;
    for (std::size_t i = 0; i < observed.size(); ++i) {
        if (expected[i] < 5.0) {
            pooled_obs += observed[i];
            pooled_exp += expected[i];
            continue;
        }
        chi2 += (observed[i] - expected[i]) * (observed[i] - expected[i]) / expected[i];
        ++cells;
    }
    if (pooled_exp >= 5.0) {
        chi2 += (pooled_obs - pooled_exp) * (pooled_obs - pooled_exp) / pooled_exp;
        ++cells;
    } else if (pooled_obs > 20.0) {
        chi2 += 1e9; // many samples where the pdf says there are (almost) none
    }
    FitResult r;
    r.chi2 = chi2;
    r.dof = cells - 1;
    r.p_value = r.dof > 0 ? chi2_upper_tail(chi2, r.dof) : 1.0;
    r.sampled_fraction = double(non_delta) / samples;
    r.pdf_integral = integral;
    return r;
}

// The directional albedo: the integral of bsdf_eval (f |cos|) over the sphere, by the midpoint rule, and
// the same from bsdf_sample's weights, which include the delta lobes.
double albedo_by_quadrature(const Bsdf& b, vec3 wo, int channel = 1, int n = 300)
{
    double sum = 0.0;
    for (int it = 0; it < n; ++it)
        for (int ip = 0; ip < 2 * n; ++ip) {
            double theta = (it + 0.5) * pi / n, phi = (ip + 0.5) * pi / n;
            sum += gpu::bsdf_eval(b, wo, direction(float(theta), float(phi)))[channel] * std::sin(theta);
        }
    return sum * (pi / n) * (pi / n);
}

struct SampledAlbedo {
    double mean = 0.0;
    double standard_error = 0.0;
};

SampledAlbedo albedo_by_sampling(const Bsdf& b, vec3 wo, unsigned seed, int channel = 1, bool importance = false,
                                 int samples = 200000)
{
    Uniform u(seed);
    double sum = 0.0, sum2 = 0.0;
    for (int i = 0; i < samples; ++i) {
        BsdfSample s;
        double w = 0.0;
        if (gpu::bsdf_sample(b, wo, u.three(), s))
            w = s.weight[channel] * (importance ? s.eta * s.eta : 1.0f);
        sum += w;
        sum2 += w * w;
    }
    SampledAlbedo a;
    a.mean = sum / samples;
    a.standard_error = std::sqrt(std::max(0.0, sum2 / samples - a.mean * a.mean) / samples);
    return a;
}

struct Case {
    MaterialSpec material;
    float theta_o; // degrees
    bool front_face = true;
};

std::string describe(const Case& c)
{
    return std::string(c.material.name) + " at theta_o = " + std::to_string(c.theta_o) + (c.front_face ? "" : " (inside)");
}

// Rough lobes only (no deltas): every sample is a direction the chi-square test can bin.
const std::vector<Case>& rough_cases()
{
    static const std::vector<Case> cases = {
        {{"lambert", vec3(0.8f), 0.0f, 1.0f, 0.0f}, 30.0f},
        {{"plastic r0.5", vec3(0.5f, 0.2f, 0.1f), 0.0f, 0.5f}, 10.0f},
        {{"plastic r0.5", vec3(0.5f, 0.2f, 0.1f), 0.0f, 0.5f}, 75.0f},
        {{"plastic r0.2 ior 2", vec3(0.2f), 0.0f, 0.2f, 1.0f, vec3(1.0f), 0.0f, 2.0f}, 60.0f},
        {{"metal r0.3", vec3(0.9f, 0.6f, 0.3f), 1.0f, 0.3f}, 0.0f},
        {{"metal r0.3", vec3(0.9f, 0.6f, 0.3f), 1.0f, 0.3f}, 70.0f},
        {{"metal r0.6", vec3(1.0f), 1.0f, 0.6f}, 45.0f},
        {{"metal r1", vec3(1.0f), 1.0f, 1.0f}, 85.0f},
        {{"half metal r0.4", vec3(0.7f), 0.5f, 0.4f}, 40.0f},
        {{"rough glass r0.5", vec3(1.0f), 0.0f, 0.5f, 1.0f, vec3(1.0f), 1.0f, 1.5f}, 20.0f},
        {{"rough glass r0.5", vec3(1.0f), 0.0f, 0.5f, 1.0f, vec3(1.0f), 1.0f, 1.5f}, 70.0f},
        {{"rough glass r0.5", vec3(1.0f), 0.0f, 0.5f, 1.0f, vec3(1.0f), 1.0f, 1.5f}, 30.0f, false},
        {{"rough glass r0.5", vec3(1.0f), 0.0f, 0.5f, 1.0f, vec3(1.0f), 1.0f, 1.5f}, 60.0f, false}, // TIR region
        {{"rough glass r0.3 tinted", vec3(0.9f, 0.5f, 0.2f), 0.0f, 0.3f, 1.0f, vec3(1.0f), 1.0f, 1.33f}, 45.0f},
        {{"rough thin wall r0.4", vec3(0.8f), 0.0f, 0.4f, 1.0f, vec3(1.0f), 1.0f, 1.5f, true}, 50.0f},
        {{"half transmissive r0.7", vec3(0.6f), 0.0f, 0.7f, 1.0f, vec3(1.0f), 0.5f, 1.5f}, 35.0f},
        {{"coloured specular r0.5", vec3(0.3f), 0.0f, 0.5f, 0.7f, vec3(1.0f, 0.3f, 0.3f), 0.0f, 1.5f}, 55.0f},
    };
    return cases;
}

// Chi-square test of the sampled directions of case c seen from its theta_o (at phi 0.3) against its pdf.
void expect_samples_follow_the_pdf(const Case& c, unsigned seed, int samples)
{
    Bsdf b = make(c.material, c.front_face);
    FitResult r = goodness_of_fit(b, direction(glm::radians(c.theta_o), 0.3f), seed, samples);
    EXPECT_GT(r.p_value, per_test_significance())
        << describe(c) << ": chi2 " << r.chi2 << " with " << r.dof << " degrees of freedom";
    // The pdf integrates to the fraction of samples that come back (the rest end the path).
    EXPECT_NEAR(r.pdf_integral, r.sampled_fraction, 0.01) << describe(c);
    EXPECT_LE(r.pdf_integral, 1.001) << describe(c);
}

TEST(Bsdf, SampledDirectionsFollowThePdf)
{
    ASSERT_LE(rough_cases().size() + 3 + 8, std::size_t(chi2_test_count)); // + the clearcoat tests' 6 + 2
    unsigned seed = 1;
    for (const Case& c : rough_cases())
        expect_samples_follow_the_pdf(c, seed++, 200000);
}

TEST(Bsdf, NonDeltaPartOfSmoothMaterialsFollowsThePdf)
{
    // Smooth plastic: a delta specular layer over a Lambertian base; the base's samples must fit its pdf
    // and the delta samples (their own cell here) must come in the share bsdf_pdf leaves over.
    unsigned seed = 100;
    for (float theta : {0.0f, 60.0f, 85.0f}) {
        Bsdf b = make({"smooth plastic", vec3(0.6f, 0.4f, 0.2f), 0.0f, 0.0f});
        FitResult r = goodness_of_fit(b, direction(glm::radians(theta), 1.0f), seed++);
        EXPECT_GT(r.p_value, per_test_significance()) << "smooth plastic at " << theta << ": chi2 " << r.chi2;
        EXPECT_LT(r.sampled_fraction, 1.0);
    }
}

TEST(Bsdf, SampleWeightsAverageToTheQuadratureAlbedo)
{
    unsigned seed = 200;
    for (const Case& c : rough_cases()) {
        Bsdf b = make(c.material, c.front_face);
        vec3 wo = direction(glm::radians(c.theta_o), 0.3f);
        for (int channel : {0, 2}) {
            double quadrature = albedo_by_quadrature(b, wo, channel);
            SampledAlbedo sampled = albedo_by_sampling(b, wo, seed++, channel);
            // 4.5 standard errors, plus the quadrature's own error on the narrowest lobes.
            EXPECT_NEAR(sampled.mean, quadrature, 4.5 * sampled.standard_error + 2e-3 * quadrature)
                << describe(c) << ", channel " << channel;
        }
    }
}

TEST(Bsdf, IsReciprocal)
{
    Uniform u(7);
    for (const Case& c : rough_cases()) {
        Bsdf b = make(c.material, c.front_face);
        int checked = 0;
        for (int i = 0; i < 400; ++i) {
            vec3 wo = gpu::sample_uniform_sphere(glm::vec2(u(), u()));
            vec3 wi = gpu::sample_uniform_sphere(glm::vec2(u(), u()));
            if (std::abs(wo.z) < 0.05f || std::abs(wi.z) < 0.05f)
                continue;
            // f(wo, wi) / eta_o^2 = f(wi, wo) / eta_i^2 (Veach's thesis, eq. 5.14): across a refracting
            // interface the radiance BTDF carries the eta^2 of the side the light leaves into.
            float eta_o = 1.0f, eta_i = 1.0f;
            if (!b.thin && wo.z * wi.z < 0.0f) {
                float eta = wo.z > 0.0f ? b.eta : 1.0f / b.eta; // index on wi's side over wo's
                eta_i = eta;
            }
            vec3 forward = gpu::bsdf_eval(b, wo, wi) / std::abs(wi.z) / (eta_o * eta_o);
            vec3 backward = gpu::bsdf_eval(b, wi, wo) / std::abs(wo.z) / (eta_i * eta_i);
            for (int k = 0; k < 3; ++k)
                ASSERT_NEAR(forward[k], backward[k], 1e-4f * (1.0f + std::abs(forward[k])))
                    << describe(c) << ", pair " << i << ", channel " << k;
            checked += glm::length(forward) > 0.0f;
        }
        EXPECT_GT(checked, 50) << describe(c) << ": too few non-zero pairs to prove anything";
    }
}

TEST(Bsdf, ConservesEnergy)
{
    // White furnace per BSDF: the directional albedo never exceeds 1, in the importance (eta-free) sense
    // for refraction.
    unsigned seed = 300;
    for (const Case& c : rough_cases())
        for (float theta : {0.0f, 45.0f, 80.0f, 89.0f}) {
            Bsdf b = make(c.material, c.front_face);
            SampledAlbedo a = albedo_by_sampling(b, direction(glm::radians(theta), 0.0f), seed++, 1, true, 50000);
            EXPECT_LE(a.mean, 1.0 + 4.0 * a.standard_error + 1e-4) << describe(c) << ", theta_o " << theta;
        }
}

TEST(Bsdf, WhiteLambertianReflectsEverything)
{
    Bsdf b = make({"white", vec3(1.0f), 0.0f, 1.0f, 0.0f});
    for (float theta : {0.0f, 30.0f, 60.0f, 85.0f}) {
        vec3 wo = direction(glm::radians(theta), 0.5f);
        EXPECT_NEAR(albedo_by_quadrature(b, wo, 1, 400), 1.0, 1e-4);
        // The cosine-weighted sampling cancels f cos exactly: every weight is the albedo.
        Uniform u(11);
        for (int i = 0; i < 100; ++i) {
            BsdfSample s;
            ASSERT_TRUE(gpu::bsdf_sample(b, wo, u.three(), s));
            EXPECT_NEAR(s.weight.y, 1.0f, 1e-5f);
        }
    }
}

TEST(Bsdf, MirrorReflectsEverythingExactly)
{
    Bsdf b = make({"mirror", vec3(1.0f), 1.0f, 0.0f});
    EXPECT_FALSE(gpu::bsdf_has_non_delta(b));
    Uniform u(12);
    for (float theta : {0.0f, 40.0f, 89.0f}) {
        vec3 wo = direction(glm::radians(theta), 2.0f);
        BsdfSample s;
        ASSERT_TRUE(gpu::bsdf_sample(b, wo, u.three(), s));
        EXPECT_TRUE(s.delta);
        EXPECT_NEAR(glm::length(s.wi - vec3(-wo.x, -wo.y, wo.z)), 0.0f, 1e-5f);
        EXPECT_NEAR(s.weight.x, 1.0f, 1e-5f);
        EXPECT_EQ(gpu::bsdf_eval(b, wo, s.wi), vec3(0.0f)); // deltas are never evaluated
    }
}

TEST(Bsdf, SmoothGlassSplitsByExactFresnel)
{
    // Entering ior 1.5 at 60 degrees: F = (Rs + Rp) / 2 from the Fresnel equations.
    const double theta = glm::radians(60.0), n = 1.5;
    double cos_i = std::cos(theta), cos_t = std::sqrt(1.0 - std::pow(std::sin(theta) / n, 2));
    double rs = (cos_i - n * cos_t) / (cos_i + n * cos_t), rp = (n * cos_i - cos_t) / (n * cos_i + cos_t);
    double fresnel = 0.5 * (rs * rs + rp * rp);
    EXPECT_NEAR(gpu::fresnel_dielectric(float(cos_i), 1.5f), fresnel, 1e-6);

    Bsdf outside = make({"glass", vec3(1.0f), 0.0f, 0.0f, 1.0f, vec3(1.0f), 1.0f, 1.5f}, true);
    vec3 wo = direction(float(theta), 0.0f);
    Uniform u(13);
    int reflected = 0, samples = 40000;
    for (int i = 0; i < samples; ++i) {
        BsdfSample s;
        ASSERT_TRUE(gpu::bsdf_sample(outside, wo, u.three(), s));
        ASSERT_TRUE(s.delta);
        if (s.wi.z > 0.0f) {
            ++reflected;
            EXPECT_NEAR(s.weight.y, 1.0f, 1e-5f);
        } else {
            // Snell: sin(theta_t) = sin(theta) / 1.5; the radiance scales by 1 / eta^2.
            EXPECT_NEAR(std::sqrt(s.wi.x * s.wi.x + s.wi.y * s.wi.y), std::sin(theta) / n, 1e-5);
            EXPECT_NEAR(s.weight.y, 1.0 / (n * n), 1e-5);
            EXPECT_FLOAT_EQ(s.eta, 1.5f);
        }
    }
    double share = double(reflected) / samples, se = std::sqrt(fresnel * (1 - fresnel) / samples);
    EXPECT_NEAR(share, fresnel, 4.5 * se);

    // From inside beyond the critical angle (41.8 degrees) everything reflects.
    Bsdf inside = make({"glass", vec3(1.0f), 0.0f, 0.0f, 1.0f, vec3(1.0f), 1.0f, 1.5f}, false);
    for (int i = 0; i < 100; ++i) {
        BsdfSample s;
        ASSERT_TRUE(gpu::bsdf_sample(inside, direction(glm::radians(45.0f), 0.0f), u.three(), s));
        EXPECT_GT(s.wi.z, 0.0f);
        EXPECT_NEAR(s.weight.y, 1.0f, 1e-5f);
    }
}

TEST(Bsdf, ThinWallTransmitsWithoutBending)
{
    Bsdf b = make({"thin", vec3(1.0f), 0.0f, 0.0f, 1.0f, vec3(1.0f), 1.0f, 1.5f, true});
    vec3 wo = direction(glm::radians(50.0f), 1.0f);
    Uniform u(14);
    int transmitted = 0;
    for (int i = 0; i < 2000; ++i) {
        BsdfSample s;
        ASSERT_TRUE(gpu::bsdf_sample(b, wo, u.three(), s));
        if (s.wi.z < 0.0f) {
            ++transmitted;
            EXPECT_NEAR(glm::length(s.wi + wo), 0.0f, 1e-5f);
            EXPECT_NEAR(s.weight.y, 1.0f, 1e-5f); // no radiance scaling: the same medium on both sides
        }
    }
    EXPECT_GT(transmitted, 1500);
}

TEST(Bsdf, SpecularFactorZeroRemovesTheLayer)
{
    // KHR_materials_specular with specularFactor 0: exactly Lambertian, base_color / pi.
    Bsdf b = make({"diffuse", vec3(0.3f, 0.5f, 0.7f), 0.0f, 0.2f, 0.0f});
    Uniform u(15);
    for (int i = 0; i < 200; ++i) {
        vec3 wo = gpu::sample_cosine_hemisphere(glm::vec2(u(), u()));
        vec3 wi = gpu::sample_cosine_hemisphere(glm::vec2(u(), u()));
        vec3 f = gpu::bsdf_eval(b, wo, wi);
        for (int k = 0; k < 3; ++k)
            EXPECT_NEAR(f[k], b.base_color[k] / pi * wi.z, 1e-6);
    }
}

TEST(Bsdf, MetalFollowsTheGltfAppendix)
{
    // Appendix B: metal = F_schlick(baseColor) V_GGX D_GGX with V = 0.5 / (NdotL sqrt(NdotV^2 (1 - a^2) + a^2)
    // + NdotV sqrt(NdotL^2 (1 - a^2) + a^2)), written out independently here.
    const float roughness = 0.45f, a = roughness * roughness, a2 = a * a;
    Bsdf b = make({"metal", vec3(0.95f, 0.64f, 0.54f), 1.0f, roughness});
    vec3 wo = direction(glm::radians(35.0f), 0.0f), wi = direction(glm::radians(50.0f), 2.6f);
    vec3 h = glm::normalize(wo + wi);
    float nv = wo.z, nl = wi.z, nh = h.z, vh = glm::dot(wo, h);
    float d = a2 / float(pi * std::pow(nh * nh * (a2 - 1.0f) + 1.0f, 2.0f));
    float v = 0.5f / (nl * std::sqrt(nv * nv * (1 - a2) + a2) + nv * std::sqrt(nl * nl * (1 - a2) + a2));
    vec3 f = b.base_color + (vec3(1.0f) - b.base_color) * std::pow(1.0f - vh, 5.0f);
    vec3 expected = f * v * d * nl;
    vec3 got = gpu::bsdf_eval(b, wo, wi);
    for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(got[k], expected[k], 1e-5f * (1.0f + expected[k]));
}

// ============================================================================== KHR_materials_clearcoat

// Rough coats over rough bases: every sample is a direction the chi-square test can bin.
const std::vector<Case>& coat_cases()
{
    static const std::vector<Case> cases = {
        {coated({"coated white lambert", vec3(1.0f), 0.0f, 1.0f, 0.0f}, 1.0f, 0.3f), 30.0f},
        {coated({"coated lambert, narrow coat", vec3(0.5f), 0.0f, 1.0f, 0.0f}, 1.0f, 0.1f), 60.0f},
        {coated({"coated metal r0.5", vec3(0.9f, 0.6f, 0.3f), 1.0f, 0.5f}, 0.7f, 0.4f), 45.0f},
        {coated({"coated rough glass r0.5", vec3(1.0f), 0.0f, 0.5f, 1.0f, vec3(1.0f), 1.0f, 1.5f}, 1.0f, 0.2f), 20.0f},
        {coated({"plastic r0.5, tilted coat", vec3(0.5f, 0.2f, 0.1f), 0.0f, 0.5f}, 1.0f, 0.3f, vec3(0.3f, 0.0f, 1.0f)), 40.0f},
        {coated({"coated dark plastic", vec3(0.05f), 0.0f, 0.6f}, 1.0f, 0.5f), 80.0f},
    };
    return cases;
}

TEST(BsdfClearcoat, SampledDirectionsFollowThePdf)
{
    unsigned seed = 400;
    for (const Case& c : coat_cases())
        expect_samples_follow_the_pdf(c, seed++, 100000);
}

TEST(BsdfClearcoat, SmoothCoatLeavesTheBaseToThePdf)
{
    // A smooth coat (the extension's default roughness 0) is a delta mirror: the rough base's samples fit the
    // pdf, and the coat's come in the share the pdf leaves over.
    unsigned seed = 500;
    for (float theta : {10.0f, 75.0f}) {
        Bsdf b = make(coated({"smooth coat on plastic", vec3(0.6f, 0.4f, 0.2f), 0.0f, 0.5f}, 1.0f, 0.0f));
        ASSERT_TRUE(gpu::bsdf_has_non_delta(b));
        FitResult r = goodness_of_fit(b, direction(glm::radians(theta), 1.0f), seed++, 100000);
        EXPECT_GT(r.p_value, per_test_significance()) << "smooth coat at " << theta << ": chi2 " << r.chi2;
        EXPECT_LT(r.sampled_fraction, 0.999);
    }
}

TEST(BsdfClearcoat, SampleWeightsAverageToTheQuadratureAlbedo)
{
    unsigned seed = 600;
    for (const Case& c : coat_cases()) {
        Bsdf b = make(c.material, c.front_face);
        vec3 wo = direction(glm::radians(c.theta_o), 0.3f);
        const int channel = 0;
        double quadrature = albedo_by_quadrature(b, wo, channel);
        SampledAlbedo sampled = albedo_by_sampling(b, wo, seed++, channel, false, 100000);
        EXPECT_NEAR(sampled.mean, quadrature, 4.5 * sampled.standard_error + 2e-3 * quadrature) << describe(c);
    }
}

TEST(BsdfClearcoat, FollowsTheExtensionsFormula)
{
    // fresnel_coat: f = (1 - c F) f_base + c F D V (n_c.l), F = 0.04 + 0.96 (1 - n_c.v)^5, D and V the
    // glTF Appendix B forms (V = 0.5 / (NdotL sqrt(NdotV^2 (1 - a^2) + a^2) + NdotV sqrt(NdotL^2 (1 - a^2) +
    // a^2))), written out here in the coat's frame; f_base from the uncoated material.
    const float c = 0.8f, roughness = 0.35f, a = roughness * roughness, a2 = a * a;
    const vec3 n = glm::normalize(vec3(0.2f, -0.1f, 1.0f));
    MaterialSpec base{"plastic", vec3(0.4f, 0.5f, 0.6f), 0.0f, 0.6f};
    Bsdf uncoated = make(base);
    Bsdf b = make(coated(base, c, roughness, n));
    Uniform u(16);
    for (int i = 0; i < 200; ++i) {
        vec3 wo = gpu::sample_cosine_hemisphere(glm::vec2(u(), u()));
        vec3 wi = gpu::sample_cosine_hemisphere(glm::vec2(u(), u()));
        float nv = glm::dot(n, wo), nl = glm::dot(n, wi);
        if (nv <= 0.05f || nl <= 0.05f)
            continue;
        float nh = glm::dot(n, glm::normalize(wo + wi));
        float d = a2 / float(pi * std::pow(nh * nh * (a2 - 1.0f) + 1.0f, 2.0f));
        float v = 0.5f / (nl * std::sqrt(nv * nv * (1 - a2) + a2) + nv * std::sqrt(nl * nl * (1 - a2) + a2));
        float fresnel = 0.04f + 0.96f * std::pow(1.0f - nv, 5.0f);
        vec3 expected = (1.0f - c * fresnel) * gpu::bsdf_eval(uncoated, wo, wi) + vec3(c * fresnel * d * v * nl);
        vec3 got = gpu::bsdf_eval(b, wo, wi);
        for (int k = 0; k < 3; ++k)
            ASSERT_NEAR(got[k], expected[k], 1e-5f * (1.0f + expected[k])) << "pair " << i << ", channel " << k;
    }
}

TEST(BsdfClearcoat, CoatLobeIsReciprocalApartFromItsViewFresnel)
{
    // Over a black base (no diffuse, no specular layer) the coated BSDF is the coat alone,
    // f = c F(n.wo) D G2 / (4 |n.wo| |n.wi|): dividing out the view-dependent Fresnel factor (the one
    // thing that breaks reciprocity in the extension's model) leaves a symmetric function of the pair.
    Bsdf b = make(coated({"black base", vec3(0.0f), 0.0f, 0.5f, 0.0f}, 0.9f, 0.4f));
    ASSERT_FALSE(gpu::bsdf_is_black(b));
    auto fresnel = [](float cos_theta) { return 0.04f + 0.96f * std::pow(1.0f - cos_theta, 5.0f); };
    Uniform u(17);
    int checked = 0;
    for (int i = 0; i < 300; ++i) {
        vec3 wo = gpu::sample_cosine_hemisphere(glm::vec2(u(), u()));
        vec3 wi = gpu::sample_cosine_hemisphere(glm::vec2(u(), u()));
        if (wo.z < 0.05f || wi.z < 0.05f)
            continue;
        float forward = gpu::bsdf_eval(b, wo, wi).x / (fresnel(wo.z) * wi.z);
        float backward = gpu::bsdf_eval(b, wi, wo).x / (fresnel(wi.z) * wo.z);
        ASSERT_GT(forward, 0.0f) << "pair " << i;
        ASSERT_NEAR(forward, backward, 1e-4f * (forward + backward)) << "pair " << i;
        ++checked;
    }
    EXPECT_GT(checked, 200);
}

TEST(BsdfClearcoat, ConservesEnergy)
{
    // White furnace per direction: a coat over white bases (Lambertian, rough metal, rough glass in the
    // importance sense) never returns more than it receives, smooth or rough. (A white glTF plastic is no
    // subject: Appendix B's fresnel_mix weighs its diffuse base by 1 - F(v.h) per direction, and the
    // uncoated material itself returns about 1.14 at 80 degrees.)
    const std::vector<MaterialSpec> bases = {
        {"white lambert", vec3(1.0f), 0.0f, 1.0f, 0.0f},
        {"white metal r0.5", vec3(1.0f), 1.0f, 0.5f},
        {"white rough glass r0.3", vec3(1.0f), 0.0f, 0.3f, 1.0f, vec3(1.0f), 1.0f, 1.5f},
    };
    unsigned seed = 700;
    for (const MaterialSpec& base : bases)
        for (float roughness : {0.0f, 0.3f, 1.0f})
            for (float theta : {0.0f, 45.0f, 80.0f, 89.0f}) {
                Bsdf b = make(coated(base, 1.0f, roughness));
                SampledAlbedo a = albedo_by_sampling(b, direction(glm::radians(theta), 0.0f), seed++, 1, true, 20000);
                EXPECT_LE(a.mean, 1.0 + 4.0 * a.standard_error + 1e-4)
                    << base.name << " under a coat of roughness " << roughness << ", theta_o " << theta;
            }
}

TEST(BsdfClearcoat, SmoothCoatOverWhiteLambertianReturnsEverything)
{
    // The smooth coat reflects c F exactly and leaves (1 - c F) to a base that returns all of it: the albedo
    // is exactly 1 at every angle, whichever lobe a sample takes.
    unsigned seed = 800;
    for (float theta : {0.0f, 50.0f, 85.0f}) {
        Bsdf b = make(coated({"white lambert", vec3(1.0f), 0.0f, 1.0f, 0.0f}, 1.0f, 0.0f));
        SampledAlbedo a = albedo_by_sampling(b, direction(glm::radians(theta), 0.7f), seed++, 1, false, 100000);
        EXPECT_NEAR(a.mean, 1.0, 4.5 * a.standard_error + 1e-4) << "theta_o " << theta;
        // The delta samples weigh c F / P(coat) and go to the mirror direction about the coat's normal.
        vec3 wo = direction(glm::radians(theta), 0.7f);
        Uniform u(seed);
        int deltas = 0;
        for (int i = 0; i < 2000; ++i) {
            BsdfSample s;
            ASSERT_TRUE(gpu::bsdf_sample(b, wo, u.three(), s));
            if (!s.delta)
                continue;
            ++deltas;
            EXPECT_NEAR(glm::length(s.wi - vec3(-wo.x, -wo.y, wo.z)), 0.0f, 1e-5f);
        }
        EXPECT_GT(deltas, 0);
    }
}

} // namespace
} // namespace rs
