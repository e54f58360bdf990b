#include "bvh/wide_traversal.h"

#include "shared/intersect.h"
#include "shared/wide_traversal.h"

namespace rs {

std::optional<Hit> trace_wide(std::span<const gpu::WideBvhNode> nodes, std::span<const gpu::Triangle> triangles,
                              const Ray& ray, bool any_hit, WideTraversalCounts* counts)
{
    WideTraversalCounts c;
    std::optional<Hit> hit;
    auto done = [&] {
        if (counts) {
            counts->nodes += c.nodes;
            counts->triangles += c.triangles;
            counts->steps += c.steps;
        }
        return hit;
    };
    if (nodes.empty() || triangles.empty())
        return done();
    const gpu::WatertightRay wray = gpu::watertight_ray(ray.origin, ray.direction);
    const glm::vec3 inv = safe_inverse(ray.direction);
    float t_max = ray.t_max;
    std::uint32_t stack[gpu::RS_WIDE_BVH_STACK_SIZE];
    float stack_t[gpu::RS_WIDE_BVH_STACK_SIZE];
    std::uint32_t size = 0, item = 0;
    for (;;) {
        ++c.steps;
        if (item & gpu::RS_WIDE_LEAF) {
            const std::uint32_t first = item & gpu::RS_WIDE_LEAF_FIRST_MASK;
            const std::uint32_t end = first + ((item & ~gpu::RS_WIDE_LEAF) >> gpu::RS_WIDE_LEAF_COUNT_SHIFT) + 1;
            for (std::uint32_t i = first; i < end; ++i) {
                ++c.triangles;
                ++c.steps;
                const gpu::Triangle& tri = triangles[i];
                float t;
                glm::vec3 bary;
                if (gpu::intersect_triangle(wray, tri.v0, tri.v1, tri.v2, ray.t_min, t_max, t, bary)) {
                    hit = Hit{t, i, bary};
                    if (any_hit)
                        return done();
                    t_max = t;
                }
            }
        } else {
            ++c.nodes;
            const gpu::WideBvhNode& n = nodes[item];
            glm::vec4 t = gpu::intersect_child_boxes(ray.origin, inv, n, ray.t_min, t_max);
            glm::uvec4 child = n.child;
            gpu::order_children(t, child);
            if (t.x < gpu::RS_WIDE_MISS) {
                for (int k = 3; k >= 1; --k)
                    if (t[k] < gpu::RS_WIDE_MISS) {
                        stack[size] = child[k];
                        stack_t[size++] = t[k];
                    }
                item = child.x;
                continue;
            }
        }
        // As lib/traverse.glsl: a pending child beyond the closest hit is dropped.
        bool popped = false;
        while (size > 0) {
            --size;
            if (gpu::child_may_hold_closer(stack_t[size], t_max)) {
                item = stack[size];
                popped = true;
                break;
            }
        }
        if (!popped)
            return done();
    }
}

} // namespace rs
