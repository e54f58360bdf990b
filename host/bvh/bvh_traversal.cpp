// Stack-based traversal, written as the GLSL loop is: box-test both children, push the farther, descend
// into the nearer. Only the farther child is ever pushed, so the stack never holds more entries than the
// tree is deep, which the builder keeps within RS_BVH_STACK_SIZE.
#include "bvh/bvh_traversal.h"

#include <cassert>
#include <cmath>

#include "shared/intersect_shapes.h"

namespace rs {
namespace {

// The builder's one-node placeholder for a tree without triangles: a node with count 0 would otherwise read
// as an inner node whose children do not exist.
bool is_empty(const Bvh& bvh)
{
    return bvh.nodes.empty() || (bvh.nodes.size() == 1 && bvh.nodes[0].count == 0);
}

// Shared by trace_closest (any_hit = false) and trace_any (any_hit = true, returns at the first hit).
template <bool any_hit>
bool traverse(const Bvh& bvh, std::span<const gpu::Triangle> triangles, const Ray& ray, Hit& hit)
{
    if (is_empty(bvh))
        return false;
    const gpu::BvhNode* nodes = bvh.nodes.data();
    const gpu::WatertightRay wray = gpu::watertight_ray(ray.origin, ray.direction);
    const glm::vec3 inv_direction = safe_inverse(ray.direction);
    const float t_min = ray.t_min;
    float t_max = ray.t_max;
    bool found = false;

    if (gpu::intersect_box(ray.origin, inv_direction, nodes[0].bounds_min, nodes[0].bounds_max, t_min, t_max) < 0.0f)
        return false;

    std::uint32_t stack[gpu::RS_BVH_STACK_SIZE];
    std::uint32_t stack_size = 0;
    std::uint32_t node = 0;
    for (;;) {
        const gpu::BvhNode& n = nodes[node];
        if (n.count > 0) {
            for (std::uint32_t i = n.first; i < n.first + n.count; ++i) {
                const gpu::Triangle& tri = triangles[i];
                float t;
                glm::vec3 bary;
                if (gpu::intersect_primitive(wray, ray.origin, ray.direction, tri, t_min, t_max, t, bary)) {
                    hit = Hit{t, i, bary};
                    if constexpr (any_hit)
                        return true;
                    found = true;
                    t_max = t; // later boxes and triangles only need to beat this hit
                }
            }
            if (stack_size == 0)
                break;
            node = stack[--stack_size];
            continue;
        }

        std::uint32_t near_child = node + 1;
        std::uint32_t far_child = n.first;
        const gpu::BvhNode& a = nodes[near_child];
        const gpu::BvhNode& b = nodes[far_child];
        float t_near = gpu::intersect_box(ray.origin, inv_direction, a.bounds_min, a.bounds_max, t_min, t_max);
        float t_far = gpu::intersect_box(ray.origin, inv_direction, b.bounds_min, b.bounds_max, t_min, t_max);
        const bool hit_near = t_near >= 0.0f;
        const bool hit_far = t_far >= 0.0f;
        if (hit_near && hit_far) {
            if (t_far < t_near) {
                const std::uint32_t swap = near_child;
                near_child = far_child;
                far_child = swap;
            }
            assert(stack_size < gpu::RS_BVH_STACK_SIZE);
            stack[stack_size++] = far_child;
            node = near_child;
        } else if (hit_near) {
            node = near_child;
        } else if (hit_far) {
            node = far_child;
        } else {
            if (stack_size == 0)
                break;
            node = stack[--stack_size];
        }
    }
    return found;
}

} // namespace

glm::vec3 safe_inverse(glm::vec3 direction)
{
    // 1e30 keeps (bound - origin) * inverse finite for any finite bound, so the slab test never computes
    // 0 * inf = NaN for a ray that lies in a slab plane.
    constexpr float tiny = 1e-30f;
    glm::vec3 d;
    for (int a = 0; a < 3; ++a)
        d[a] = std::abs(direction[a]) < tiny ? std::copysign(tiny, direction[a]) : direction[a];
    return 1.0f / d;
}

std::optional<Hit> trace_closest(const Bvh& bvh, std::span<const gpu::Triangle> triangles, const Ray& ray)
{
    Hit hit{};
    if (traverse<false>(bvh, triangles, ray, hit))
        return hit;
    return std::nullopt;
}

bool trace_any(const Bvh& bvh, std::span<const gpu::Triangle> triangles, const Ray& ray)
{
    Hit hit{};
    return traverse<true>(bvh, triangles, ray, hit);
}

} // namespace rs
