#include "bench/traced_scene.h"

#include <chrono>

namespace rs::bench {

TracedScene prepare_scene(std::span<const glm::vec3> positions, const BvhBuildOptions& options, double* seconds)
{
    TracedScene scene;
    const auto start = std::chrono::steady_clock::now();
    scene.bvh = build_bvh(positions, options);
    if (seconds)
        *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::uint32_t root = 0;
    scene.wide_nodes =
        widen_bvh(scene.bvh.nodes, std::span<const std::uint32_t>(&root, 1), options.wide_node_cost, options.threads).nodes;
    scene.triangles.reserve(scene.bvh.prim_order.size());
    for (std::uint32_t source : scene.bvh.prim_order) {
        gpu::Triangle t{};
        t.v0 = positions[3 * std::size_t(source)];
        t.v1 = positions[3 * std::size_t(source) + 1];
        t.v2 = positions[3 * std::size_t(source) + 2];
        t.source = source;
        scene.triangles.push_back(t);
    }
    return scene;
}

} // namespace rs::bench
