// Stack-based traversal, written as the GLSL loop is: box-test both children, push the farther, descend
// into the nearer. Only the farther child is ever pushed, so the stack never holds more entries than the
// tree is deep, which the builder keeps within RS_BVH_STACK_SIZE; two-level BVHs (docs/instancing.md) go
// through the same loop.
#include "bvh/bvh_traversal.h"

#include <cassert>
#include <cmath>

#include "shared/hit_filter.h"
#include "shared/intersect_shapes.h"

namespace rs {
namespace {

// The builder's one-node placeholder for a tree without triangles: a node with count 0 would otherwise read
// as an inner node whose children do not exist.
bool is_empty(std::span<const gpu::BvhNode> nodes)
{
    return nodes.empty() || (nodes.size() == 1 && nodes[0].count == 0);
}

// A ray in the space the loop is in (world, or an instance's object space), with what the tests precompute.
struct LocalRay {
    glm::vec3 origin;
    glm::vec3 direction;
    glm::vec3 inv_direction;
    gpu::WatertightRay wray;
};

LocalRay local_ray(glm::vec3 origin, glm::vec3 direction)
{
    return LocalRay{origin, direction, safe_inverse(direction), gpu::watertight_ray(origin, direction)};
}

// The affine 3x4 matrices of shared/layout.h (Instance): three rows.
glm::vec3 transform_point(const glm::vec4 (&rows)[3], glm::vec3 p)
{
    return {glm::dot(glm::vec3(rows[0]), p) + rows[0].w, glm::dot(glm::vec3(rows[1]), p) + rows[1].w,
            glm::dot(glm::vec3(rows[2]), p) + rows[2].w};
}

glm::vec3 transform_vector(const glm::vec4 (&rows)[3], glm::vec3 v)
{
    return {glm::dot(glm::vec3(rows[0]), v), glm::dot(glm::vec3(rows[1]), v), glm::dot(glm::vec3(rows[2]), v)};
}

// Shared by trace_closest (any_hit = false) and trace_any (any_hit = true, returns at the first hit). One
// stack serves both levels: entering an instance records the stack size, and popping back down to it
// means its BLAS is done and the ray returns to world space. A top-level leaf at depth Dt leaves at most
// Dt - 1 entries below its BLAS's at most Db - 1, which pack_scene keeps within RS_BVH_STACK_SIZE.
template <bool any_hit>
bool traverse(const SceneBvh& bvh, const Ray& ray, Hit& hit)
{
    if (is_empty(bvh.nodes))
        return false;
    const gpu::BvhNode* nodes = bvh.nodes.data();
    const LocalRay world = local_ray(ray.origin, ray.direction);
    LocalRay local = world;
    const float t_min = ray.t_min;
    float t_max = ray.t_max;
    bool found = false;

    if (gpu::intersect_box(ray.origin, world.inv_direction, nodes[0].bounds_min, nodes[0].bounds_max, t_min, t_max) < 0.0f)
        return false;

    constexpr std::uint32_t no_base = ~0u;
    bool in_blas = bvh.instances.empty(); // a single-level tree is one BLAS in world space
    std::uint32_t blas_base = no_base;    // stack size when the current instance was entered
    std::uint32_t instance = 0;
    std::uint32_t stack[gpu::RS_BVH_STACK_SIZE];
    std::uint32_t stack_size = 0;
    std::uint32_t node = 0;
    for (;;) {
        const gpu::BvhNode& n = nodes[node];
        if (n.count > 0 && !in_blas) {
            // A top-level leaf holds one instance: its BLAS is walked in object space.
            instance = n.first;
            const gpu::Instance& inst = bvh.instances[instance];
            local = local_ray(transform_point(inst.world_to_object, ray.origin),
                              transform_vector(inst.world_to_object, ray.direction));
            in_blas = true;
            blas_base = stack_size;
            node = inst.blas.x;
            continue;
        }
        if (n.count > 0) {
            for (std::uint32_t i = n.first; i < n.first + n.count; ++i) {
                const gpu::Triangle& tri = bvh.primitives[i];
                float t;
                glm::vec3 bary;
                if (gpu::intersect_primitive(local.wray, local.origin, local.direction, tri, t_min, t_max, t, bary) &&
                    !gpu::back_face_culled(tri, local.direction) &&
                    ((tri.flags & gpu::RS_TRIANGLE_HIT_FILTERED) == 0u || !bvh.filter ||
                     bvh.filter(tri, i, bary, local.origin, local.direction))) {
                    hit = Hit{t, i, bary, instance};
                    if constexpr (any_hit)
                        return true;
                    found = true;
                    t_max = t; // later boxes and triangles only need to beat this hit
                }
            }
        } else {
            std::uint32_t near_child = node + 1;
            std::uint32_t far_child = n.first;
            const gpu::BvhNode& a = nodes[near_child];
            const gpu::BvhNode& b = nodes[far_child];
            float t_near = gpu::intersect_box(local.origin, local.inv_direction, a.bounds_min, a.bounds_max, t_min, t_max);
            float t_far = gpu::intersect_box(local.origin, local.inv_direction, b.bounds_min, b.bounds_max, t_min, t_max);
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
                continue;
            }
            if (hit_near || hit_far) {
                node = hit_near ? near_child : far_child;
                continue;
            }
        }
        if (in_blas && stack_size == blas_base) {
            in_blas = false;
            blas_base = no_base;
            local = world;
        }
        if (stack_size == 0)
            break;
        node = stack[--stack_size];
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

std::optional<Hit> trace_closest(const SceneBvh& bvh, const Ray& ray)
{
    Hit hit{};
    if (traverse<false>(bvh, ray, hit))
        return hit;
    return std::nullopt;
}

bool trace_any(const SceneBvh& bvh, const Ray& ray)
{
    Hit hit{};
    return traverse<true>(bvh, ray, hit);
}

std::optional<Hit> trace_closest(const Bvh& bvh, std::span<const gpu::Triangle> triangles, const Ray& ray)
{
    return trace_closest(SceneBvh{bvh.nodes, triangles, {}}, ray);
}

bool trace_any(const Bvh& bvh, std::span<const gpu::Triangle> triangles, const Ray& ray)
{
    return trace_any(SceneBvh{bvh.nodes, triangles, {}}, ray);
}

} // namespace rs
