// The benchmark's ray batches, generated on the host from a scene and a seed and uploaded once:
//   primary:    pinhole camera rays through pixel centres, in 8x8 pixel tiles (each tile one workgroup,
//               each 8-pixel row one lavapipe subgroup and one 8-ray Embree packet);
//   incoherent: origins uniform in the scene bounds, directions uniform on the sphere;
//   diffuse:    from each primary hit, a cosine-distributed direction about the geometric normal on the
//               side the primary ray came from (the first bounce of a path tracer);
//   shadow:     from each primary hit towards the scene's light point, ending just before it (any-hit).
// Secondary rays start at offset_ray_origin (shared/ray_offset.h) so that they do not hit their own surface.
// Directions are unit vectors, so t is a distance in metres.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "bench/bench_scenes.h"
#include "bench/ray_order.h"
#include "shared/trace_layout.h"

namespace rs::bench {

struct RayBatch {
    std::string name; // primary, incoherent, diffuse, shadow
    bool any_hit = false;
    std::vector<gpu::TraceRay> rays;
    // How the GPU takes them for the bench's figure; the other order is measured beside it.
    RayOrdering ordering = RayOrdering::as_given;
};

std::vector<gpu::TraceRay> primary_rays(const Camera& camera, std::uint32_t width, std::uint32_t height);
std::vector<gpu::TraceRay> incoherent_rays(const Bounds& bounds, std::size_t count, std::uint64_t seed);

// positions: the scene's triangles in input order (three per triangle); hits: the primary rays' closest
// hits, TraceHit::primitive indexing those triangles. Only rays that hit make secondary rays.
std::vector<gpu::TraceRay> diffuse_rays(std::span<const gpu::TraceRay> primary, std::span<const gpu::TraceHit> hits,
                                        std::span<const glm::vec3> positions, std::uint64_t seed);
std::vector<gpu::TraceRay> shadow_rays(std::span<const gpu::TraceRay> primary, std::span<const gpu::TraceHit> hits,
                                       std::span<const glm::vec3> positions, glm::vec3 light);

} // namespace rs::bench
