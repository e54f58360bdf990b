#include "packed/device_bvh.h"

#include "bvh/wide_bvh.h"

namespace rs {

DeviceBvh device_bvh(const PackedScene& scene)
{
    // A single-level scene keeps the world instance record, which its traversal never enters: its root is
    // node 0 in both layouts.
    const bool two_level = scene.instancing.instances > 0;
    std::vector<std::uint32_t> roots{0};
    if (two_level)
        for (const gpu::Instance& instance : scene.instances)
            roots.push_back(instance.blas.x);
    WideBvh wide = widen_bvh(scene.bvh.nodes, roots, scene.bvh_options.wide_node_cost);
    DeviceBvh device{std::move(wide.nodes), scene.instances};
    if (two_level)
        for (std::size_t i = 0; i < device.instances.size(); ++i)
            device.instances[i].blas.x = wide.roots[i + 1];
    return device;
}

} // namespace rs
