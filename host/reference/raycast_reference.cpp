#include "reference/raycast_reference.h"

#include <cmath>

#include "reference/reference_camera.h"
#include "bvh/bvh_traversal.h"
#include "shared/intersect_shapes.h"
#include "shared/random.h"
#include "shared/ray_offset.h"

namespace rs {

namespace {

struct Irradiance {
    glm::vec3 to_light; // unit
    float distance;
    glm::vec3 value;    // W m^-2 perpendicular to to_light
};

// KHR_lights_punctual: inverse-square falloff, the spec's range window, the spot cone's smooth edge.
Irradiance light_at(const gpu::Light& light, glm::vec3 p)
{
    if (light.kind.x == gpu::RS_LIGHT_DIRECTIONAL)
        return {-glm::vec3(light.direction), std::numeric_limits<float>::infinity(), glm::vec3(light.intensity)};
    glm::vec3 d = glm::vec3(light.position) - p;
    float dist = std::sqrt(std::max(glm::dot(d, d), 1e-12f));
    Irradiance e{d / dist, dist, glm::vec3(light.intensity) / (dist * dist)};
    if (light.position.w > 0.0f)
        e.value *= glm::clamp(1.0f - std::pow(dist / light.position.w, 4.0f), 0.0f, 1.0f);
    if (light.kind.x == gpu::RS_LIGHT_SPOT) {
        float a = glm::clamp((glm::dot(glm::vec3(light.direction), -e.to_light) - light.cone.x) * light.cone.y, 0.0f, 1.0f);
        e.value *= a * a;
    }
    return e;
}

glm::vec3 shade(const PackedScene& scene, const gpu::FrameParams& frame, glm::vec3 origin, glm::vec3 dir)
{
    std::optional<Hit> hit = trace_closest(scene_bvh(scene), Ray{origin, dir});
    if (!hit)
        return glm::vec3(0.0f);
    const WorldHit world = world_hit(scene, *hit); // the primitive in world space (instances, docs/instancing.md)
    const gpu::Triangle& tri = world.primitive;
    const gpu::TriangleShading& sh = world.shading;
    const gpu::Material& m = scene.materials[tri.material];
    glm::vec3 b = world.bary;
    glm::vec3 p, ng;
    gpu::surface_point(tri, b, p, ng); // also the analytic primitives (their normal is the geometric one)
    glm::vec3 ns = ng;
    if (tri.flags & gpu::RS_TRIANGLE_HAS_NORMALS)
        ns = glm::normalize(glm::vec3(sh.n0) * b.x + glm::vec3(sh.n1) * b.y + glm::vec3(sh.n2) * b.z);
    bool front = glm::dot(ng, dir) < 0.0f;
    if (!front) {
        ng = -ng;
        ns = -ns;
    }
    if (glm::dot(ns, dir) >= 0.0f)
        ns = ng;
    glm::vec3 L(0.0f);
    if (front || (m.flags.x & gpu::RS_MATERIAL_DOUBLE_SIDED))
        L += glm::vec3(m.emission);
    L += glm::vec3(m.ambient) * glm::vec3(frame.ambient);
    glm::vec3 shadow_origin = gpu::offset_ray_origin(p, ng);
    for (const gpu::Light& light : scene.lights) {
        Irradiance e = light_at(light, p);
        float n_l = glm::dot(ns, e.to_light);
        if (n_l <= 0.0f || glm::dot(ng, e.to_light) <= 0.0f || e.value == glm::vec3(0.0f))
            continue;
        if (trace_any(scene_bvh(scene), Ray{shadow_origin, e.to_light, 0.0f, e.distance * (1.0f - 1e-5f)}))
            continue;
        glm::vec3 r = glm::reflect(-e.to_light, ns);
        float v_r = std::max(glm::dot(-dir, r), 0.0f);
        L += (glm::vec3(m.diffuse) * n_l + glm::vec3(m.specular) * std::pow(v_r, m.diffuse.w)) * e.value;
    }
    return L;
}

} // namespace

Image render_raycast_reference(const PackedScene& scene, const gpu::FrameParams& frame, std::uint32_t spp)
{
    const std::uint32_t w = frame.image.x, h = frame.image.y;
    Image image(w, h);
    glm::vec3 origin(frame.camera_origin);
    for (std::uint32_t y = 0; y < h; ++y) {
        for (std::uint32_t x = 0; x < w; ++x) {
            glm::vec3 sum(0.0f);
            for (std::uint32_t k = 0; k < spp; ++k) {
                std::uint32_t rng = gpu::rng_start(y * w + x, k, frame.options.x);
                glm::vec3 dir = reference_camera_direction(frame, x, y, rng);
                sum += shade(scene, frame, origin, dir);
            }
            image.at(x, y) = sum / float(spp);
        }
    }
    return image;
}

} // namespace rs
