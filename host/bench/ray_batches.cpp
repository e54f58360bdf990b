#include "bench/ray_batches.h"

#include <cmath>
#include <limits>

#include "bench/random_stream.h"
#include "shared/ray_offset.h"
#include "shared/sampling.h"

namespace rs::bench {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kPi = 3.14159265358979f;

// The hit point and the unit geometric normal facing the incoming ray.
void hit_frame(const gpu::TraceRay& ray, const gpu::TraceHit& hit, std::span<const glm::vec3> positions, glm::vec3& point,
               glm::vec3& normal)
{
    const glm::vec3* v = &positions[3 * std::size_t(hit.primitive)];
    point = ray.origin + hit.t * ray.direction;
    normal = glm::normalize(glm::cross(v[1] - v[0], v[2] - v[0]));
    if (glm::dot(normal, ray.direction) > 0.0f)
        normal = -normal;
}

bool usable(const gpu::TraceHit& hit, std::size_t triangles)
{
    return hit.primitive != gpu::RS_TRACE_MISS && hit.primitive < triangles && std::isfinite(hit.t);
}

} // namespace

std::vector<gpu::TraceRay> primary_rays(const Camera& camera, std::uint32_t width, std::uint32_t height)
{
    // The same camera model as shaders/lib/camera.glsl and make_frame_params.
    const glm::mat4& m = camera.camera_to_world;
    const float tan_half = std::tan(0.5f * camera.yfov);
    const float aspect = float(width) / float(height);
    const glm::vec3 origin(m[3]);
    const glm::vec3 right = glm::normalize(glm::vec3(m[0])) * tan_half * aspect;
    const glm::vec3 up = glm::normalize(glm::vec3(m[1])) * tan_half;
    const glm::vec3 forward = -glm::normalize(glm::vec3(m[2]));
    std::vector<gpu::TraceRay> rays;
    rays.reserve(std::size_t(width) * height);
    constexpr std::uint32_t tile = 8;
    for (std::uint32_t ty = 0; ty < height; ty += tile)
        for (std::uint32_t tx = 0; tx < width; tx += tile)
            for (std::uint32_t y = ty; y < std::min(height, ty + tile); ++y)
                for (std::uint32_t x = tx; x < std::min(width, tx + tile); ++x) {
                    const float u = 2.0f * (float(x) + 0.5f) / float(width) - 1.0f;
                    const float v = 1.0f - 2.0f * (float(y) + 0.5f) / float(height);
                    rays.push_back({origin, 0.0f, glm::normalize(forward + u * right + v * up), kInf});
                }
    return rays;
}

std::vector<gpu::TraceRay> incoherent_rays(const Bounds& bounds, std::size_t count, std::uint64_t seed)
{
    RandomStream random(seed ^ 0x1c0e4e47ull);
    std::vector<gpu::TraceRay> rays;
    rays.reserve(count);
    for (std::size_t i = 0; i < count; ++i) {
        glm::vec3 o;
        for (int a = 0; a < 3; ++a)
            o[a] = random.uniform(bounds.min[a], bounds.max[a]);
        // Uniform on the sphere (Archimedes): z uniform in [-1, 1], azimuth uniform.
        const float z = random.uniform(-1.0f, 1.0f);
        const float phi = random.uniform(0.0f, 2.0f * kPi);
        const float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
        rays.push_back({o, 0.0f, glm::vec3(r * std::cos(phi), r * std::sin(phi), z), kInf});
    }
    return rays;
}

std::vector<gpu::TraceRay> diffuse_rays(std::span<const gpu::TraceRay> primary, std::span<const gpu::TraceHit> hits,
                                        std::span<const glm::vec3> positions, std::uint64_t seed)
{
    RandomStream random(seed ^ 0xd1ff05eull);
    std::vector<gpu::TraceRay> rays;
    const std::size_t triangles = positions.size() / 3;
    for (std::size_t i = 0; i < primary.size() && i < hits.size(); ++i) {
        if (!usable(hits[i], triangles))
            continue;
        glm::vec3 p, n;
        hit_frame(primary[i], hits[i], positions, p, n);
        // Cosine-weighted about the normal, with the path tracer's sampling routine (shared/sampling.h).
        const float u0 = random.next_float();
        const float u1 = random.next_float();
        const glm::vec3 d = gpu::to_world(gpu::make_frame(n), gpu::sample_cosine_hemisphere(glm::vec2(u0, u1)));
        rays.push_back({gpu::offset_ray_origin(p, n), 0.0f, glm::normalize(d), kInf});
    }
    return rays;
}

std::vector<gpu::TraceRay> shadow_rays(std::span<const gpu::TraceRay> primary, std::span<const gpu::TraceHit> hits,
                                       std::span<const glm::vec3> positions, glm::vec3 light)
{
    std::vector<gpu::TraceRay> rays;
    const std::size_t triangles = positions.size() / 3;
    for (std::size_t i = 0; i < primary.size() && i < hits.size(); ++i) {
        if (!usable(hits[i], triangles))
            continue;
        glm::vec3 p, n;
        hit_frame(primary[i], hits[i], positions, p, n);
        const glm::vec3 o = gpu::offset_ray_origin(p, n);
        const glm::vec3 to_light = light - o;
        const float distance = glm::length(to_light);
        if (!(distance > 0.0f))
            continue;
        rays.push_back({o, 0.0f, to_light / distance, distance * (1.0f - 1e-5f)});
    }
    return rays;
}

} // namespace rs::bench
