// glTF alphaMode / alphaCutoff / doubleSided (3.9.4, 3.9.6): what the loader reads, the material flags they
// become (host/scene/material.cpp), and the CPU traversal's hit filter (host/packed/hit_filter.h), which the
// GPU tests (tests/gpu/test_alpha_modes_gpu.cpp) compare the shaders against.
#include <cstring>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "bvh/bvh_traversal.h"
#include "packed/hit_filter.h"
#include "packed/packed_scene.h"
#include "scene/gltf_loader.h"
#include "scene/material.h"
#include "scene/scene_error.h"
#include "shared/hit_filter.h"
#include "support/instanced_scene.h"
#include "support/test_scenes.h"
#include "support/test_support.h"

using nlohmann::json;

namespace rs {
namespace {

// One triangle per material, each in the z = 0 plane facing +z.
json triangles_document(const json& materials)
{
    std::vector<float> positions;
    std::vector<std::uint16_t> indices;
    json primitives = json::array();
    for (std::size_t i = 0; i < materials.size(); ++i) {
        float x = float(2 * i);
        for (float p : {x, 0.0f, 0.0f, x + 1.0f, 0.0f, 0.0f, x, 1.0f, 0.0f})
            positions.push_back(p);
    }
    std::vector<unsigned char> bin(positions.size() * 4);
    std::memcpy(bin.data(), positions.data(), bin.size());
    json accessors = json::array();
    for (std::size_t i = 0; i < materials.size(); ++i) {
        accessors.push_back({{"bufferView", 0}, {"byteOffset", 36 * i}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"},
                             {"min", {2.0 * i, 0, 0}}, {"max", {2.0 * i + 1, 1, 0}}});
        primitives.push_back({{"attributes", {{"POSITION", i}}}, {"material", i}});
    }
    return {{"asset", {{"version", "2.0"}}},
            {"buffers", {{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + test::base64(bin)}}}},
            {"bufferViews", {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", bin.size()}}}},
            {"accessors", accessors},
            {"meshes", {{{"primitives", primitives}}}},
            {"nodes", {{{"mesh", 0}}}},
            {"scenes", {{{"nodes", {0}}}}},
            {"materials", materials}};
}

Scene load(const json& j, std::string& warnings)
{
    std::filesystem::path file = test::scratch_dir() / "alpha.gltf";
    std::ofstream(file) << j.dump();
    std::ostringstream w;
    Scene s = load_gltf(file, w);
    warnings = w.str();
    return s;
}

TEST(AlphaModes, LoaderReadsAlphaModeCutoffAndDoubleSided)
{
    json materials = json::array({json::object(),
                                  {{"alphaMode", "MASK"}, {"alphaCutoff", 0.3}},
                                  {{"alphaMode", "MASK"}},
                                  {{"alphaMode", "BLEND"}, {"doubleSided", true}}});
    std::string warnings;
    Scene s = load(triangles_document(materials), warnings);
    EXPECT_EQ(warnings, "");
    ASSERT_EQ(s.materials.size(), 4u);
    EXPECT_EQ(s.materials[0].alpha_mode, Material::AlphaMode::opaque);
    EXPECT_TRUE(s.materials[0].cull_back_faces) << "doubleSided defaults to false";
    EXPECT_EQ(s.materials[1].alpha_mode, Material::AlphaMode::mask);
    EXPECT_FLOAT_EQ(s.materials[1].alpha_cutoff, 0.3f);
    EXPECT_FLOAT_EQ(s.materials[2].alpha_cutoff, 0.5f) << "the default cutoff";
    EXPECT_EQ(s.materials[3].alpha_mode, Material::AlphaMode::blend);
    EXPECT_FALSE(s.materials[3].cull_back_faces);

    gpu::Material g = to_gpu_material(s.materials[1]);
    EXPECT_EQ(g.flags.x & (gpu::RS_MATERIAL_ALPHA_MASK | gpu::RS_MATERIAL_ALPHA_BLEND), gpu::RS_MATERIAL_ALPHA_MASK);
    float cutoff;
    std::memcpy(&cutoff, &g.flags.y, 4);
    EXPECT_FLOAT_EQ(cutoff, 0.3f);
    EXPECT_NE(g.flags.x & gpu::RS_MATERIAL_CULL_BACK_FACES, 0u);
    g = to_gpu_material(s.materials[3]);
    EXPECT_EQ(g.flags.x & (gpu::RS_MATERIAL_ALPHA_MASK | gpu::RS_MATERIAL_ALPHA_BLEND | gpu::RS_MATERIAL_CULL_BACK_FACES),
              gpu::RS_MATERIAL_ALPHA_BLEND);
    EXPECT_EQ(to_gpu_material(s.materials[0]).flags.x & (gpu::RS_MATERIAL_ALPHA_MASK | gpu::RS_MATERIAL_ALPHA_BLEND), 0u);

    // The primitives of alpha-tested materials carry the hit filter's flag, those of culling materials the
    // culling flag, and no others: materials 1 and 2 (MASK) cull and test alpha, 3 (BLEND) tests alpha, 0 culls.
    PackedScene packed = pack_scene(s);
    for (const gpu::Triangle& t : packed.triangles) {
        EXPECT_EQ((t.flags & gpu::RS_TRIANGLE_HIT_FILTERED) != 0u, t.material != 0u) << "material " << t.material;
        EXPECT_EQ((t.flags & gpu::RS_TRIANGLE_CULL_BACK_FACES) != 0u, t.material != 3u) << "material " << t.material;
    }
    s.materials[0].cull_back_faces = false;
    packed = pack_scene(s);
    for (const gpu::Triangle& t : packed.triangles)
        EXPECT_EQ((t.flags & gpu::RS_TRIANGLE_CULL_BACK_FACES) != 0u, t.material == 1u || t.material == 2u)
            << "material " << t.material;
}

TEST(AlphaModes, UnknownModeWarnsAndNegativeCutoffIsAnError)
{
    std::string warnings;
    Scene s = load(triangles_document(json::array({{{"alphaMode", "CUTOUT"}}})), warnings);
    EXPECT_NE(warnings.find("materials[0].alphaMode: unknown mode \"CUTOUT\""), std::string::npos) << warnings;
    EXPECT_EQ(s.materials[0].alpha_mode, Material::AlphaMode::opaque);
    try {
        load(triangles_document(json::array({{{"alphaMode", "MASK"}, {"alphaCutoff", -0.5}}})), warnings);
        ADD_FAILURE() << "a negative alphaCutoff loaded";
    } catch (const SceneError& e) {
        EXPECT_NE(std::string(e.what()).find("materials[0].alphaCutoff: expected a number >= 0"), std::string::npos) << e.what();
    }
}

TEST(AlphaModes, TransmissiveSingleSidedMaterialsAreNotCulled)
{
    Material glass;
    glass.transmission = 1.0f;
    glass.cull_back_faces = true;
    EXPECT_EQ(to_gpu_material(glass).flags.x & gpu::RS_MATERIAL_CULL_BACK_FACES, 0u)
        << "light leaves a closed glass mesh through its back faces";
    glass.transmission = 0.0f;
    EXPECT_NE(to_gpu_material(glass).flags.x & gpu::RS_MATERIAL_CULL_BACK_FACES, 0u);
}

// A quad of material 0 at z = 0 facing +z, traced on the CPU with the packed scene's hit filter.
struct QuadTrace {
    Scene scene;
    PackedScene packed;
    explicit QuadTrace(const Material& m)
    {
        scene.materials.push_back(m);
        test::add_mesh(scene, test::quad_mesh({-1, -1, 0}, {2, 0, 0}, {0, 2, 0}, 0));
        packed = pack_scene(scene);
    }
    bool hits(glm::vec3 origin, glm::vec3 direction) const
    {
        return trace_closest(scene_bvh(packed), Ray{origin, direction}).has_value();
    }
};

// The traversal's specialization constants (shared/layout.h, RS_SPEC_*) switch the hit filter off only for
// scenes without an alpha-tested primitive, back-face culling only for scenes without a culling one, the
// two-level walk only for single-level BVHs and the analytic shapes' intersectors only for triangle-only
// scenes: switched off wrongly, the GPU tests of alpha modes, culling, instancing and analytic shapes would
// render these scenes wrong.
TEST(AlphaModes, TraversalSpecializationSwitchesOffOnlyWhatTheSceneDoesNotUse)
{
    auto spec = [](const PackedScene& p) { return traversal_specialization(p.triangles, p.instancing.instances); };
    Material opaque;
    opaque.cull_back_faces = false;
    for (std::uint32_t id : {gpu::RS_SPEC_TWO_LEVEL, gpu::RS_SPEC_HIT_FILTER, gpu::RS_SPEC_CULL_BACK_FACES, gpu::RS_SPEC_ANALYTIC})
        EXPECT_EQ(spec(QuadTrace(opaque).packed)[id], 0u) << id;
    for (Material::AlphaMode mode : {Material::AlphaMode::mask, Material::AlphaMode::blend}) {
        Material m = opaque;
        m.alpha_mode = mode;
        EXPECT_EQ(spec(QuadTrace(m).packed)[gpu::RS_SPEC_HIT_FILTER], 1u);
        EXPECT_EQ(spec(QuadTrace(m).packed)[gpu::RS_SPEC_CULL_BACK_FACES], 0u);
    }
    Material culled = opaque;
    culled.cull_back_faces = true;
    EXPECT_EQ(spec(QuadTrace(culled).packed)[gpu::RS_SPEC_CULL_BACK_FACES], 1u);
    EXPECT_EQ(spec(QuadTrace(culled).packed)[gpu::RS_SPEC_HIT_FILTER], 0u) << "culling needs no alpha filter";

    const Scene instanced = test::instanced_scene();
    EXPECT_EQ(spec(pack_scene(instanced))[gpu::RS_SPEC_TWO_LEVEL], 1u);
    EXPECT_EQ(spec(pack_scene(instanced, {}, Instancing::never))[gpu::RS_SPEC_TWO_LEVEL], 0u);

    for (std::uint32_t kind : {gpu::RS_PRIMITIVE_SPHERE, gpu::RS_PRIMITIVE_PLANE, gpu::RS_PRIMITIVE_DISK}) {
        std::vector<gpu::Triangle> prims = QuadTrace(opaque).packed.triangles;
        prims.back().flags |= kind;
        EXPECT_EQ(traversal_specialization(prims, 0)[gpu::RS_SPEC_ANALYTIC], 1u) << kind;
    }
}

TEST(AlphaModes, CpuTraversalMasksCullsAndBlends)
{
    Material m;
    m.alpha = 0.4f;
    m.alpha_mode = Material::AlphaMode::mask;
    EXPECT_FALSE(QuadTrace(m).hits({0, 0, 1}, {0, 0, -1})) << "alpha 0.4 under the cutoff 0.5";
    m.alpha_cutoff = 0.4f;
    EXPECT_TRUE(QuadTrace(m).hits({0, 0, 1}, {0, 0, -1})) << "alpha equal to the cutoff covers";
    m.alpha_mode = Material::AlphaMode::opaque;
    m.alpha_cutoff = 0.9f;
    EXPECT_TRUE(QuadTrace(m).hits({0, 0, 1}, {0, 0, -1})) << "OPAQUE ignores alpha";

    Material single;
    single.cull_back_faces = true;
    QuadTrace culled(single);
    EXPECT_TRUE(culled.hits({0, 0, 1}, {0, 0, -1}));
    EXPECT_FALSE(culled.hits({0, 0, -1}, {0, 0, 1})) << "the back face of a single-sided material";
    single.double_sided = true;
    EXPECT_TRUE(QuadTrace(single).hits({0, 0, -1}, {0, 0, 1}));

    // BLEND: the fraction of rays that hit is alpha (binomial, 20000 rays: sigma 0.003).
    Material blend;
    blend.alpha = 0.25f;
    blend.alpha_mode = Material::AlphaMode::blend;
    QuadTrace b(blend);
    int hits = 0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
        glm::vec2 p(float(i % 200) / 200.0f - 0.5f, float(i / 200) / 100.0f - 0.5f);
        hits += b.hits(glm::vec3(p, 1.0f), glm::normalize(glm::vec3(0.01f * p, -1.0f)));
    }
    EXPECT_NEAR(double(hits) / n, 0.25, 0.015);
    // The same ray decides the same way every time.
    EXPECT_EQ(b.hits({0.1f, 0.2f, 1}, {0, 0, -1}), b.hits({0.1f, 0.2f, 1}, {0, 0, -1}));
}

} // namespace
} // namespace rs
