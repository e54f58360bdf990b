#include "reference/whitted_reference.h"

#include <array>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <vector>

#include <glm/gtc/constants.hpp>

#include "reference/reference_camera.h"
#include "bvh/bvh_traversal.h"
#include "shared/intersect_shapes.h"
#include "shared/random.h"
#include "shared/ray_offset.h"
#include "shared/ray_tree.h"

namespace rs {

namespace {

constexpr float kPi = glm::pi<float>();

float luminance(glm::vec3 c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }

bool positive(glm::vec3 c) { return c.r > 0.0f || c.g > 0.0f || c.b > 0.0f; }

// One pending branch of the ray tree.
struct Branch {
    glm::vec3 origin;
    glm::vec3 direction;
    glm::vec3 weight;
    std::uint32_t depth = 0;
    std::array<std::uint32_t, gpu::RS_MEDIA_STACK_SIZE> media{};
    std::uint32_t media_count = 0;
};

// Hit data in the form the shading below uses: normals on the side the ray came from.
struct ShadingPoint {
    glm::vec3 p;
    glm::vec3 ng;
    glm::vec3 ns;
    bool front;
    std::uint32_t material;
};

// The largest divisor of n that is at most sqrt(n): an nx x (n / nx) grid of strata.
std::uint32_t grid_columns(std::uint32_t n)
{
    std::uint32_t nx = 1;
    for (std::uint32_t c = 1; c * c <= n; ++c)
        if (n % c == 0)
            nx = c;
    return nx;
}

class WhittedTracer {
public:
    WhittedTracer(const PackedScene& scene, const gpu::FrameParams& frame) : scene_(scene), frame_(frame) {}

    std::uint64_t rays = 0;
    std::uint64_t dropped = 0;

    glm::vec3 radiance(glm::vec3 origin, glm::vec3 direction, std::uint32_t& rng)
    {
        std::vector<Branch> stack;
        stack.reserve(gpu::RS_RAY_STACK_SIZE);
        Branch camera;
        camera.origin = origin;
        camera.direction = direction;
        camera.weight = glm::vec3(1.0f);
        push(stack, camera);

        const std::uint32_t max_depth = frame_.tracing.x;
        const float min_contribution = frame_.tracing_limits.x;
        glm::vec3 L(0.0f);
        while (!stack.empty()) {
            Branch b = stack.back();
            stack.pop_back();
            ++rays;
            std::optional<Hit> hit = trace_closest(scene_bvh(scene_), Ray{b.origin, b.direction});
            if (!hit) {
                L += b.weight * glm::vec3(frame_.environment);
                continue;
            }
            ShadingPoint sp = shading_point(*hit, b.direction);
            const gpu::Material& m = scene_.materials[sp.material];
            L += b.weight * local(sp, m, b.direction, rng);
            if (b.depth >= max_depth)
                continue;
            const glm::vec3 k_refl(m.reflection);
            const glm::vec3 k_trans(m.transmission);
            const bool transmits = positive(k_trans);
            if (!transmits && !positive(k_refl))
                continue;

            // Indices on the two sides: a front face is entered from the branch's medium; a back face leads
            // out of the material into the medium that encloses it. A thin wall encloses nothing.
            const bool thin = (m.flags.x & gpu::RS_MATERIAL_THIN_WALLED) != 0;
            Branch inside = b;
            float eta1, eta2;
            if (thin) {
                eta1 = ior_of(b);
                eta2 = m.transmission.w;
            } else if (sp.front) {
                eta1 = ior_of(b);
                eta2 = m.transmission.w;
                if (transmits)
                    enter(inside, sp.material);
            } else {
                eta1 = m.transmission.w;
                if (transmits)
                    leave(inside, sp.material);
                eta2 = ior_of(inside);
            }

            glm::vec3 mirror = glm::reflect(b.direction, sp.ns);
            if (glm::dot(mirror, sp.ng) <= 0.0f)
                mirror = glm::reflect(b.direction, sp.ng);
            mirror = glm::normalize(mirror);

            glm::vec3 n_refr = sp.ns;
            glm::vec3 refracted(0.0f);
            bool refracts = transmits && snell(b.direction, n_refr, eta1 / eta2, refracted);
            if (thin) {
                refracts = transmits;
                refracted = b.direction;
            } else if (refracts && glm::dot(refracted, sp.ng) >= 0.0f) {
                n_refr = sp.ng;
                refracts = snell(b.direction, n_refr, eta1 / eta2, refracted);
            }

            glm::vec3 w_refl = k_refl;
            glm::vec3 w_trans(0.0f);
            if (m.flags.x & gpu::RS_MATERIAL_FRESNEL) {
                float f0 = m.specular_color.w >= 0.0f ? m.specular_color.w : std::pow((eta1 - eta2) / (eta1 + eta2), 2.0f);
                // The angle on the side of the lower index (the transmitted one when leaving a denser medium).
                float c = refracts && !thin && eta1 > eta2 ? -glm::dot(refracted, n_refr) : -glm::dot(b.direction, sp.ns);
                c = glm::clamp(c, 0.0f, 1.0f);
                float F = transmits && !refracts ? 1.0f : f0 + (1.0f - f0) * std::pow(1.0f - c, 5.0f);
                w_refl = F * k_refl;
                if (refracts)
                    w_trans = (1.0f - F) * k_trans;
            } else if (refracts) {
                w_trans = k_trans;
            } else if (transmits) {
                w_refl += k_trans; // total internal reflection: what would pass is reflected
            }

            if (refracts && positive(w_trans) && luminance(b.weight * w_trans) >= min_contribution) {
                Branch t = inside;
                t.depth = b.depth + 1;
                t.origin = gpu::offset_ray_origin(sp.p, -sp.ng);
                t.direction = glm::normalize(refracted);
                t.weight = b.weight * w_trans;
                push(stack, t);
            }
            if (positive(w_refl) && luminance(b.weight * w_refl) >= min_contribution) {
                Branch r = b;
                r.depth = b.depth + 1;
                r.origin = gpu::offset_ray_origin(sp.p, sp.ng);
                const float lobe = m.reflection.w;
                if (lobe <= 0.0f) {
                    r.direction = mirror;
                    r.weight = b.weight * w_refl;
                    push(stack, r);
                } else {
                    const std::uint32_t n = b.depth == 0 ? std::max(frame_.tracing.z, 1u) : 1u;
                    const std::uint32_t nx = grid_columns(n);
                    r.weight = b.weight * w_refl / float(n);
                    for (std::uint32_t i = 0; i < n; ++i) {
                        glm::vec2 u = stratum(i, n, nx, rng);
                        glm::vec3 d = phong_lobe_direction(mirror, lobe, u);
                        if (glm::dot(d, sp.ng) <= 0.0f)
                            continue;
                        r.direction = d;
                        push(stack, r);
                    }
                }
            }
        }
        return L;
    }

private:
    void push(std::vector<Branch>& stack, const Branch& b)
    {
        if (stack.size() < gpu::RS_RAY_STACK_SIZE) {
            stack.push_back(b);
            return;
        }
        std::size_t lightest = 0;
        for (std::size_t i = 1; i < stack.size(); ++i)
            if (luminance(stack[i].weight) < luminance(stack[lightest].weight))
                lightest = i;
        if (luminance(b.weight) > luminance(stack[lightest].weight))
            stack[lightest] = b;
        ++dropped;
    }

    float ior_of(const Branch& b) const
    {
        return b.media_count == 0 ? 1.0f : scene_.materials[b.media[b.media_count - 1]].transmission.w;
    }

    static void enter(Branch& b, std::uint32_t material)
    {
        if (b.media_count == gpu::RS_MEDIA_STACK_SIZE) {
            for (std::uint32_t i = 0; i + 1 < b.media_count; ++i)
                b.media[i] = b.media[i + 1];
            --b.media_count;
        }
        b.media[b.media_count++] = material;
    }

    static void leave(Branch& b, std::uint32_t material)
    {
        for (std::uint32_t i = b.media_count; i > 0; --i) {
            if (b.media[i - 1] != material)
                continue;
            for (std::uint32_t j = i - 1; j + 1 < b.media_count; ++j)
                b.media[j] = b.media[j + 1];
            --b.media_count;
            return;
        }
    }

    // Snell's law with n on the incident side and eta = eta1 / eta2: the transmitted direction
    // eta d + (eta cos_i - cos_t) n, where cos_t^2 = 1 - eta^2 (1 - cos_i^2); false where that is negative
    // (total internal reflection).
    static bool snell(glm::vec3 d, glm::vec3 n, float eta, glm::vec3& t)
    {
        float cos_i = -glm::dot(d, n);
        float cos_t2 = 1.0f - eta * eta * (1.0f - cos_i * cos_i);
        if (!(cos_t2 > 0.0f))
            return false;
        t = eta * d + (eta * cos_i - std::sqrt(cos_t2)) * n;
        return true;
    }

    // Two numbers, x then y, in cell i of the nx-column grid of n cells.
    static glm::vec2 stratum(std::uint32_t i, std::uint32_t n, std::uint32_t nx, std::uint32_t& rng)
    {
        float jx = gpu::rng_next(rng);
        float jy = gpu::rng_next(rng);
        return {(float(i % nx) + jx) / float(nx), (float(i / nx) + jy) / float(n / nx)};
    }

    // The Phong lobe cos^e around `axis`: cos(alpha) = u.x^(1 / (e + 1)), azimuth 2 pi u.y, in the frame of
    // Duff et al., JCGT 6(1), 2017, listing 3.
    static glm::vec3 phong_lobe_direction(glm::vec3 axis, float e, glm::vec2 u)
    {
        float cos_a = std::pow(u.x, 1.0f / (e + 1.0f));
        float sin_a = std::sqrt(std::max(0.0f, 1.0f - cos_a * cos_a));
        float phi = 2.0f * kPi * u.y;
        float sign = axis.z >= 0.0f ? 1.0f : -1.0f;
        float a = -1.0f / (sign + axis.z);
        float b = axis.x * axis.y * a;
        glm::vec3 t(1.0f + sign * axis.x * axis.x * a, sign * b, -sign * axis.x);
        glm::vec3 bt(b, sign + axis.y * axis.y * a, -axis.y);
        return glm::normalize(t * (sin_a * std::cos(phi)) + bt * (sin_a * std::sin(phi)) + axis * cos_a);
    }

    ShadingPoint shading_point(const Hit& hit, glm::vec3 dir) const
    {
        const WorldHit world = world_hit(scene_, hit); // the primitive in world space (docs/instancing.md)
        const gpu::Triangle& prim = world.primitive;
        const glm::vec3 bary = world.bary;
        ShadingPoint sp;
        gpu::surface_point(prim, bary, sp.p, sp.ng);
        sp.ns = sp.ng;
        if (prim.flags & gpu::RS_TRIANGLE_HAS_NORMALS) {
            const gpu::TriangleShading& sh = world.shading;
            glm::vec3 n = glm::vec3(sh.n0) * bary.x + glm::vec3(sh.n1) * bary.y + glm::vec3(sh.n2) * bary.z;
            if (glm::length(n) > 0.0f)
                sp.ns = glm::normalize(n);
        }
        sp.front = glm::dot(sp.ng, dir) < 0.0f;
        if (!sp.front) {
            sp.ng = -sp.ng;
            sp.ns = -sp.ns;
        }
        if (glm::dot(sp.ns, dir) >= 0.0f)
            sp.ns = sp.ng;
        sp.material = prim.material;
        return sp;
    }

    // Emission, ambient, and the Phong term of every light with its shadow test.
    glm::vec3 local(const ShadingPoint& sp, const gpu::Material& m, glm::vec3 dir, std::uint32_t& rng)
    {
        glm::vec3 ka(m.ambient), kd(m.diffuse);
        if (m.checker.w > 0.0f) {
            // Cubic cells in world space, looked up a hair behind the front face.
            glm::vec3 front = sp.front ? sp.ng : -sp.ng;
            glm::vec3 cell = glm::floor((sp.p - front * (1e-4f * m.checker.w)) / m.checker.w);
            if ((int(cell.x) + int(cell.y) + int(cell.z)) & 1) {
                // The second colour, with ambient in the same luminance ratio to diffuse as the first.
                if (luminance(kd) > 0.0f)
                    ka = glm::vec3(m.checker) * (luminance(ka) / luminance(kd));
                kd = glm::vec3(m.checker);
            }
        }
        const glm::vec3 ks(m.specular);
        const float q = m.diffuse.w;
        const glm::vec3 v = -dir;
        glm::vec3 L(0.0f);
        if (sp.front || (m.flags.x & gpu::RS_MATERIAL_DOUBLE_SIDED))
            L += glm::vec3(m.emission);
        L += ka * glm::vec3(frame_.ambient);
        auto phong = [&](glm::vec3 l, float n_l) {
            glm::vec3 r = 2.0f * n_l * sp.ns - l;
            return kd * n_l + ks * std::pow(std::max(glm::dot(v, r), 0.0f), q);
        };
        const glm::vec3 shadow_origin = gpu::offset_ray_origin(sp.p, sp.ng);
        for (const gpu::Light& light : scene_.lights) {
            if (light.kind.x == gpu::RS_LIGHT_AREA) {
                L += area_light(light, sp, phong, rng);
                continue;
            }
            glm::vec3 l;
            float distance;
            glm::vec3 E(light.intensity);
            if (light.kind.x == gpu::RS_LIGHT_DIRECTIONAL) {
                l = -glm::vec3(light.direction);
                distance = std::numeric_limits<float>::infinity();
            } else {
                glm::vec3 d = glm::vec3(light.position) - sp.p;
                distance = std::sqrt(std::max(glm::dot(d, d), 1e-12f));
                l = d / distance;
                E /= distance * distance;
                if (light.position.w > 0.0f)
                    E *= glm::clamp(1.0f - std::pow(distance / light.position.w, 4.0f), 0.0f, 1.0f);
                if (light.kind.x == gpu::RS_LIGHT_SPOT) {
                    float s = glm::clamp((glm::dot(glm::vec3(light.direction), -l) - light.cone.x) * light.cone.y, 0.0f, 1.0f);
                    E *= s * s;
                }
            }
            float n_l = glm::dot(sp.ns, l);
            if (n_l <= 0.0f || glm::dot(sp.ng, l) <= 0.0f || !positive(E))
                continue;
            ++rays;
            if (trace_any(scene_bvh(scene_), Ray{shadow_origin, l, 0.0f, distance * (1.0f - 1e-5f)}))
                continue;
            L += phong(l, n_l) * E;
        }
        return L;
    }

    // N stratified points on the light's emitters, each chosen in proportion to its power and then uniform
    // by area: irradiance Le cos(theta_y) / (d^2 pdf) per point, averaged.
    template <class Phong>
    glm::vec3 area_light(const gpu::Light& light, const ShadingPoint& sp, const Phong& phong, std::uint32_t& rng)
    {
        const std::uint32_t first = light.kind.y, count = light.kind.z, n = frame_.tracing.y;
        if (count == 0 || n == 0)
            return glm::vec3(0.0f);
        float total = 0.0f;
        for (std::uint32_t k = first; k < first + count; ++k)
            total += scene_.emitters[k].pmf;
        if (!(total > 0.0f))
            return glm::vec3(0.0f);
        const glm::vec3 origin = gpu::offset_ray_origin(sp.p, sp.ng);
        const std::uint32_t nx = grid_columns(n);
        glm::vec3 sum(0.0f);
        for (std::uint32_t i = 0; i < n; ++i) {
            glm::vec2 u = stratum(i, n, nx, rng);
            float target = u.x * total, below = 0.0f;
            std::uint32_t k = first;
            while (k + 1 < first + count && !(target < below + scene_.emitters[k].pmf)) {
                below += scene_.emitters[k].pmf;
                ++k;
            }
            const gpu::Emitter& e = scene_.emitters[k];
            u.x = glm::clamp((target - below) / e.pmf, 0.0f, 0.99999994f);
            const gpu::Triangle& prim = scene_.triangles[e.primitive];
            const gpu::Material& em = scene_.materials[prim.material];
            glm::vec3 y, ny;
            point_on(prim, u, y, ny);
            glm::vec3 to = y - sp.p;
            float d2 = glm::dot(to, to);
            glm::vec3 l = to / std::sqrt(d2);
            float cos_y = -glm::dot(ny, l);
            if (em.flags.x & gpu::RS_MATERIAL_DOUBLE_SIDED)
                cos_y = std::abs(cos_y);
            float n_l = glm::dot(sp.ns, l);
            if (!(cos_y > 0.0f) || n_l <= 0.0f || glm::dot(sp.ng, l) <= 0.0f)
                continue;
            glm::vec3 end = gpu::offset_ray_origin(y, glm::dot(ny, l) < 0.0f ? ny : -ny);
            glm::vec3 segment = end - origin;
            float length = glm::length(segment);
            ++rays;
            if (trace_any(scene_bvh(scene_), Ray{origin, segment / length, 0.0f, length}))
                continue;
            float pdf = (e.pmf / total) / e.area;
            sum += phong(l, n_l) * glm::vec3(em.emission) * (cos_y / (d2 * pdf));
        }
        return sum / float(n);
    }

    // A point uniform by area on a primitive, and its front normal.
    static void point_on(const gpu::Triangle& prim, glm::vec2 u, glm::vec3& p, glm::vec3& n)
    {
        switch (prim.flags & gpu::RS_PRIMITIVE_KIND_MASK) {
        case gpu::RS_PRIMITIVE_SPHERE: {
            float z = 1.0f - 2.0f * u.x; // Archimedes' hat-box theorem
            float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
            float phi = 2.0f * kPi * u.y;
            n = glm::vec3(r * std::cos(phi), r * std::sin(phi), z);
            p = prim.v0 + prim.v1.x * n;
            return;
        }
        case gpu::RS_PRIMITIVE_PLANE:
        case gpu::RS_PRIMITIVE_DISK: {
            glm::vec2 ab = 2.0f * u - 1.0f;
            if ((prim.flags & gpu::RS_PRIMITIVE_KIND_MASK) == gpu::RS_PRIMITIVE_DISK) {
                // Shirley and Chiu's concentric map of the square [-1, 1]^2 to the unit disk.
                float r, phi;
                if (ab.x == 0.0f && ab.y == 0.0f) {
                    r = 0.0f;
                    phi = 0.0f;
                } else if (std::abs(ab.x) > std::abs(ab.y)) {
                    r = ab.x;
                    phi = (kPi / 4.0f) * (ab.y / ab.x);
                } else {
                    r = ab.y;
                    phi = kPi / 2.0f - (kPi / 4.0f) * (ab.x / ab.y);
                }
                ab = r * glm::vec2(std::cos(phi), std::sin(phi));
            }
            p = prim.v0 + ab.x * prim.v1 + ab.y * prim.v2;
            n = glm::normalize(glm::cross(prim.v1, prim.v2));
            return;
        }
        default: {
            float s = std::sqrt(u.x);
            glm::vec3 b(1.0f - s, s * (1.0f - u.y), s * u.y);
            p = prim.v0 * b.x + prim.v1 * b.y + prim.v2 * b.z;
            n = glm::normalize(glm::cross(prim.v1 - prim.v0, prim.v2 - prim.v0));
        }
        }
    }

    const PackedScene& scene_;
    const gpu::FrameParams& frame_;
};

} // namespace

Image render_whitted_reference(const PackedScene& scene, const gpu::FrameParams& frame, std::uint32_t spp,
                               WhittedReferenceCounts* counts)
{
    if (frame.lens.x > 0.0f)
        throw std::invalid_argument("render_whitted_reference: thin-lens cameras are not implemented");
    const std::uint32_t w = frame.image.x, h = frame.image.y;
    Image image(w, h);
    WhittedTracer tracer(scene, frame);
    const glm::vec3 origin(frame.camera_origin);
    for (std::uint32_t y = 0; y < h; ++y) {
        for (std::uint32_t x = 0; x < w; ++x) {
            glm::vec3 sum(0.0f);
            std::uint32_t finite = 0;
            for (std::uint32_t k = 0; k < spp; ++k) {
                std::uint32_t rng = gpu::rng_start(y * w + x, k, frame.options.x);
                glm::vec3 dir = reference_camera_direction(frame, x, y, rng);
                glm::vec3 L = tracer.radiance(origin, dir, rng);
                if (std::isfinite(L.x) && std::isfinite(L.y) && std::isfinite(L.z)) {
                    sum += L;
                    ++finite;
                }
            }
            image.at(x, y) = finite > 0 ? sum / float(finite) : glm::vec3(0.0f);
        }
    }
    if (counts) {
        counts->rays = tracer.rays;
        counts->dropped = tracer.dropped;
    }
    return image;
}

} // namespace rs
