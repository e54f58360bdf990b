#include "packed/instancing.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include <glm/gtc/matrix_inverse.hpp>

#include "packed/hit_filter.h"
#include "packed/packed_scene.h"

namespace rs {
namespace {

// The three rows of an affine glm (column-major) matrix, as shared/layout.h's Instance stores them.
void store_rows(const glm::mat4& m, glm::vec4 (&rows)[3])
{
    for (int r = 0; r < 3; ++r)
        rows[r] = glm::vec4(m[0][r], m[1][r], m[2][r], m[3][r]);
}

glm::mat4 from_rows(const glm::vec4 (&rows)[3])
{
    glm::mat4 m(1.0f);
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c)
            m[c][r] = rows[r][c];
    return m;
}

bool finite(const glm::mat4& m)
{
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            if (!std::isfinite(m[c][r]))
                return false;
    return true;
}

// The world box of an object-space box under an affine placement: the box around its eight corners.
PrimitiveBox world_box(const glm::mat4& object_to_world, glm::vec3 lo, glm::vec3 hi)
{
    PrimitiveBox box{glm::vec3(std::numeric_limits<float>::infinity()), glm::vec3(-std::numeric_limits<float>::infinity())};
    for (int corner = 0; corner < 8; ++corner) {
        glm::vec3 p((corner & 1) ? hi.x : lo.x, (corner & 2) ? hi.y : lo.y, (corner & 4) ? hi.z : lo.z);
        glm::vec3 w(object_to_world * glm::vec4(p, 1.0f));
        box.lo = glm::min(box.lo, w);
        box.hi = glm::max(box.hi, w);
    }
    // Widened by a few ulps: the traversal transforms the ray, not the box, and rounds differently.
    glm::vec3 slack = (glm::abs(box.lo) + glm::abs(box.hi)) * 1e-6f;
    box.lo -= slack;
    box.hi += slack;
    return box;
}

bool emits(const Material& m) { return m.emission.r > 0.0f || m.emission.g > 0.0f || m.emission.b > 0.0f; }

std::uint32_t ceil_log2(std::size_t n)
{
    std::uint32_t k = 0;
    while ((std::size_t{1} << k) < n)
        ++k;
    return k;
}

} // namespace

bool invertible_placement(const glm::mat4& object_to_world)
{
    if (!finite(object_to_world))
        return false;
    const float det = glm::determinant(glm::mat3(object_to_world));
    return det != 0.0f && std::isfinite(det) && finite(glm::inverse(object_to_world));
}

std::vector<bool> instanced_meshes(const Scene& scene, Instancing mode)
{
    std::vector<bool> instanced(scene.meshes.size(), false);
    if (mode == Instancing::never)
        return instanced;
    std::vector<std::size_t> uses(scene.meshes.size(), 0);
    for (const Instance& inst : scene.instances)
        if (invertible_placement(inst.object_to_world))
            ++uses[inst.mesh];
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
        const Mesh& mesh = scene.meshes[m];
        if (uses[m] < 2 || mesh.triangles.empty())
            continue;
        bool emissive = false;
        for (std::uint32_t material : mesh.triangle_materials)
            emissive = emissive || (material < scene.materials.size() && emits(scene.materials[material]));
        instanced[m] = !emissive;
    }
    return instanced;
}

std::uint32_t blas_depth_limit(std::size_t placements)
{
    const std::uint32_t top = 1 + ceil_log2(std::max<std::size_t>(placements, 1));
    if (top + 1 > gpu::RS_BVH_STACK_SIZE)
        throw std::length_error(std::to_string(placements) + " instances are too many for a traversal stack of " +
                                std::to_string(gpu::RS_BVH_STACK_SIZE) + " entries");
    return gpu::RS_BVH_STACK_SIZE + 1 - top;
}

void add_instances(const Scene& scene, const std::vector<bool>& instanced, const BvhBuildOptions& options,
                   PackedScene& packed)
{
    gpu::Instance world{};
    store_rows(glm::mat4(1.0f), world.world_to_object);
    store_rows(glm::mat4(1.0f), world.object_to_world);
    world.blas = glm::uvec4(0u, 0u, std::uint32_t(packed.triangles.size()), gpu::RS_INSTANCE_WORLD);
    packed.instances = {world};
    packed.instancing = InstancingStats{};
    packed.instancing.max_blas_depth = packed.bvh_stats.depth;
    if (std::none_of(instanced.begin(), instanced.end(), [](bool b) { return b; }))
        return;

    std::size_t placements = packed.bvh.prim_order.empty() ? 0 : 1;
    for (const Instance& inst : scene.instances)
        placements += instanced[inst.mesh] && invertible_placement(inst.object_to_world);
    BvhBuildOptions blas_options = options;
    blas_options.max_depth = std::min(options.max_depth, blas_depth_limit(placements));

    // The BLASes after the world one, in the order of the node array without the top level; each keeps
    // absolute child and primitive indices, shifted past the top level once its size is known.
    std::vector<gpu::BvhNode> blas_nodes = packed.bvh.nodes;
    struct MeshBlas {
        std::uint32_t root = 0, first = 0, count = 0;
        glm::vec3 lo{0.0f}, hi{0.0f};
    };
    std::vector<MeshBlas> blas(scene.meshes.size());
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
        if (!instanced[m])
            continue;
        const Instance identity{std::uint32_t(m), glm::mat4(1.0f)};
        const TriangleSoup soup = flatten(scene, std::span<const Instance>(&identity, 1));
        const Bvh bvh = build_bvh(std::span<const glm::vec3>(soup.positions), blas_options);
        const BvhStats stats = bvh_stats(bvh, blas_options);
        if (bvh.prim_order.empty())
            continue; // no finite triangle: nothing to place
        packed.instancing.max_blas_depth = std::max(packed.instancing.max_blas_depth, stats.depth);
        MeshBlas& b = blas[m];
        b.root = std::uint32_t(blas_nodes.size());
        b.first = std::uint32_t(packed.triangles.size());
        b.count = std::uint32_t(bvh.prim_order.size());
        b.lo = bvh.nodes[0].bounds_min;
        b.hi = bvh.nodes[0].bounds_max;
        for (gpu::BvhNode node : bvh.nodes) {
            node.first += node.count == 0 ? b.root : b.first;
            blas_nodes.push_back(node);
        }
        for (std::uint32_t source : bvh.prim_order)
            append_triangle(packed, soup, source, source);
        ++packed.instancing.instanced_meshes;
        packed.instancing.blas_triangles += b.count;
    }

    // The top level: one instance per leaf, so that entering an instance is one step of the traversal loop.
    std::vector<PrimitiveBox> boxes;
    std::vector<std::uint32_t> records; // box -> index into packed.instances
    if (!packed.bvh.prim_order.empty()) {
        boxes.push_back(PrimitiveBox{packed.bvh.nodes[0].bounds_min, packed.bvh.nodes[0].bounds_max});
        records.push_back(0);
    }
    for (const Instance& inst : scene.instances) {
        if (!instanced[inst.mesh] || !invertible_placement(inst.object_to_world) || blas[inst.mesh].count == 0)
            continue;
        const MeshBlas& b = blas[inst.mesh];
        gpu::Instance record{};
        store_rows(glm::inverse(inst.object_to_world), record.world_to_object);
        store_rows(inst.object_to_world, record.object_to_world);
        record.blas = glm::uvec4(b.root, b.first, b.count, inst.mesh);
        boxes.push_back(world_box(inst.object_to_world, b.lo, b.hi));
        records.push_back(std::uint32_t(packed.instances.size()));
        packed.instances.push_back(record);
        packed.bounds.extend(boxes.back().lo);
        packed.bounds.extend(boxes.back().hi);
        packed.instancing.instanced_triangles += b.count;
    }
    if (boxes.empty())
        return;

    BvhBuildOptions tlas_options = options;
    tlas_options.max_leaf_size = 1;
    tlas_options.max_depth =
        std::min<std::uint32_t>(gpu::RS_BVH_STACK_SIZE, gpu::RS_BVH_STACK_SIZE + 2 - std::uint32_t(packed.instancing.max_blas_depth));
    const Bvh tlas = build_bvh(std::span<const PrimitiveBox>(boxes), tlas_options);
    const BvhStats tlas_stats = bvh_stats(tlas, tlas_options);
    const std::uint32_t shift = std::uint32_t(tlas.nodes.size());
    std::vector<gpu::BvhNode> nodes;
    nodes.reserve(tlas.nodes.size() + blas_nodes.size());
    for (gpu::BvhNode node : tlas.nodes) {
        if (node.count > 0)
            node.first = records[tlas.prim_order[node.first]];
        nodes.push_back(node);
    }
    for (gpu::BvhNode node : blas_nodes) {
        if (node.count == 0)
            node.first += shift;
        nodes.push_back(node);
    }
    for (gpu::Instance& record : packed.instances)
        record.blas.x += shift;
    packed.bvh.nodes = std::move(nodes);
    packed.instancing.instances = tlas.prim_order.size();
    packed.instancing.tlas_nodes = tlas.nodes.size();
    packed.instancing.tlas_depth = tlas_stats.depth;
}

SceneBvh scene_bvh(const PackedScene& packed)
{
    SceneBvh bvh{packed.bvh.nodes, packed.triangles, {}};
    bvh.filter = make_hit_filter(packed.triangles, packed.materials, packed.texcoords, packed.textures);
    if (packed.instancing.instances > 0)
        bvh.instances = packed.instances;
    return bvh;
}

WorldHit world_hit(const PackedScene& packed, const Hit& hit)
{
    WorldHit w{packed.triangles[hit.triangle], packed.shading[hit.triangle], hit.bary};
    if (hit.instance == 0)
        return w;
    // From the placement matrix by glm, not from the stored inverse rows the shaders use, so that the CPU
    // references check those.
    const glm::mat4 m = from_rows(packed.instances[hit.instance].object_to_world);
    const glm::mat3 normal_matrix = glm::inverseTranspose(glm::mat3(m));
    auto point = [&](glm::vec3 p) { return glm::vec3(m * glm::vec4(p, 1.0f)); };
    auto normal = [&](glm::vec4 n) {
        glm::vec3 v = normal_matrix * glm::vec3(n);
        float len = glm::length(v);
        return glm::vec4(len > 0.0f ? v / len : v, n.w);
    };
    w.primitive.v0 = point(w.primitive.v0);
    w.primitive.v1 = point(w.primitive.v1);
    w.primitive.v2 = point(w.primitive.v2);
    w.shading.n0 = normal(w.shading.n0);
    w.shading.n1 = normal(w.shading.n1);
    w.shading.n2 = normal(w.shading.n2);
    if (glm::determinant(glm::mat3(m)) < 0.0f) {
        std::swap(w.primitive.v1, w.primitive.v2);
        std::swap(w.shading.n1, w.shading.n2);
        std::swap(w.bary.y, w.bary.z);
    }
    return w;
}

} // namespace rs
