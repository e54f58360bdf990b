// The packed scene's BVH as the GPU walks it: the binary node array (PackedScene::bvh, which the host's own
// traversal and statistics keep using) collapsed into 4-wide nodes (bvh/wide_bvh.h), and the instances
// with their BLAS roots renumbered into the wide array.
#pragma once

#include <vector>

#include "packed/packed_scene.h"
#include "shared/layout.h"

namespace rs {

struct DeviceBvh {
    std::vector<gpu::WideBvhNode> nodes;  // nodes[0]: the root (of the top level in an instanced scene)
    std::vector<gpu::Instance> instances; // PackedScene::instances, blas.x a WideBvhNode index
};

// Throws std::length_error where widen_bvh does (a leaf or a scene over the wide layout's fields).
DeviceBvh device_bvh(const PackedScene& scene);

} // namespace rs
