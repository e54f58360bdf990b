// The BVH's costs by scene size (bvh_options_for, bvh/bvh.h): small scenes are built and collapsed with SAH
// costs of 1, larger ones with the lean defaults, counting each stored primitive once; pack_scene and
// device_bvh build the GPU's tree with them.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "bvh/bvh.h"
#include "bvh/wide_bvh.h"
#include "packed/device_bvh.h"
#include "packed/packed_scene.h"
#include "support/test_scenes.h"

namespace rs {
namespace {

TEST(LeafPolicy, SmallScenesGetCostsOfOneAndLargerOnesTheDefaults)
{
    const BvhBuildOptions lean;
    for (std::size_t n : {std::size_t(0), std::size_t(1), small_scene_primitives}) {
        const BvhBuildOptions o = bvh_options_for(n);
        EXPECT_EQ(o.traversal_cost, 1.0f) << n;
        EXPECT_EQ(o.wide_node_cost, 1.0f) << n;
    }
    for (std::size_t n : {small_scene_primitives + 1, std::size_t(4'000'000)}) {
        const BvhBuildOptions o = bvh_options_for(n);
        EXPECT_EQ(o.traversal_cost, lean.traversal_cost) << n;
        EXPECT_EQ(o.wide_node_cost, lean.wide_node_cost) << n;
    }
    EXPECT_GT(lean.traversal_cost, 1.0f);
    EXPECT_GT(lean.wide_node_cost, 1.0f);
}

// One sphere mesh placed three times: instanced, its triangles are stored once (a small scene); flattened,
// three times (over the bound).
Scene thrice_placed_sphere(std::size_t* mesh_triangles)
{
    Scene scene;
    scene.materials = {test::matte_material()};
    const std::uint32_t mesh = test::add_mesh(scene, test::sphere_mesh({0.0f, 0.0f, 0.0f}, 1.0f, 64, 32, 0));
    for (float x : {3.0f, 6.0f})
        scene.instances.push_back({mesh, glm::translate(glm::mat4(1.0f), glm::vec3(x, 0.0f, 0.0f))});
    *mesh_triangles = scene.meshes[mesh].triangles.size();
    return scene;
}

TEST(LeafPolicy, PackSceneCountsEachStoredPrimitiveOnce)
{
    std::size_t n = 0;
    const Scene scene = thrice_placed_sphere(&n);
    ASSERT_LE(n, small_scene_primitives);
    ASSERT_GT(3 * n, small_scene_primitives);

    const PackedScene instanced = pack_scene(scene);
    ASSERT_GT(instanced.instancing.instances, 0u);
    EXPECT_EQ(instanced.bvh_options.traversal_cost, bvh_options_for(n).traversal_cost);
    EXPECT_EQ(instanced.bvh_options.wide_node_cost, bvh_options_for(n).wide_node_cost);

    const PackedScene flat = pack_scene(scene, std::nullopt, Instancing::never);
    ASSERT_EQ(flat.instancing.instances, 0u);
    EXPECT_EQ(flat.bvh_options.traversal_cost, bvh_options_for(3 * n).traversal_cost);
    EXPECT_EQ(flat.bvh_options.wide_node_cost, bvh_options_for(3 * n).wide_node_cost);
}

// The small scene's tree is the one its costs give: smaller leaves than the defaults build, and the GPU's
// 4-wide nodes collapsed with its wide-node cost, not the default one.
TEST(LeafPolicy, SmallScenesTreeAndWideNodesFollowItsCosts)
{
    Scene scene;
    scene.materials = {test::matte_material()};
    test::add_mesh(scene, test::sphere_mesh({0.0f, 0.0f, 0.0f}, 1.0f, 48, 24, 0));
    test::add_mesh(scene, test::box_mesh({-2.0f, -2.0f, -2.0f}, {2.0f, 2.0f, 2.0f}, 0)); // a room around it

    const PackedScene small = pack_scene(scene);
    const PackedScene lean = pack_scene(scene, BvhBuildOptions{});
    ASSERT_EQ(small.bvh_options.traversal_cost, 1.0f);
    EXPECT_LT(small.bvh_stats.mean_leaf_size, lean.bvh_stats.mean_leaf_size);

    const std::uint32_t root = 0;
    const std::span<const std::uint32_t> roots(&root, 1);
    const std::size_t with_its_cost = widen_bvh(small.bvh.nodes, roots, small.bvh_options.wide_node_cost).nodes.size();
    const std::size_t with_default = widen_bvh(small.bvh.nodes, roots, BvhBuildOptions{}.wide_node_cost).nodes.size();
    ASSERT_NE(with_its_cost, with_default) << "the two costs must collapse this tree differently for the check below";
    EXPECT_EQ(device_bvh(small).nodes.size(), with_its_cost);
}

} // namespace
} // namespace rs
