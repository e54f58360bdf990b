// Host-side pieces of the path tracer: the environment map's sampling tables (host/packed/environment_map),
// the thin-walled / volume flag of transmissive materials (KHR_materials_volume) and the stages its kernel
// keeps for a scene (integrator_specialization).
#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "image/image_io.h"
#include "packed/environment_map.h"
#include "packed/packed_scene.h"
#include "scene/gltf_loader.h"
#include "scene/material.h"
#include "scene/scene_loader.h"
#include "support/test_support.h"

namespace rs {
namespace {

TEST(EnvironmentMap, TexelsAreChosenInProportionToLuminanceTimesSinTheta)
{
    Image image(6, 4);
    for (std::uint32_t y = 0; y < 4; ++y)
        for (std::uint32_t x = 0; x < 6; ++x)
            image.at(x, y) = glm::vec3(0.1f * float(x + 1), 0.2f * float(y + 1), 0.05f);
    image.at(2, 1) = glm::vec3(0.0f); // a black texel is never chosen
    EnvironmentMap map = pack_environment_map(image);
    ASSERT_EQ(map.table.size(), 6u * 4u + 4u);
    const double pi = 3.14159265358979323846;
    double total = 0.0;
    for (std::uint32_t y = 0; y < 4; ++y)
        for (std::uint32_t x = 0; x < 6; ++x) {
            glm::vec3 c = image.at(x, y);
            total += (0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b) * std::sin(pi * (y + 0.5) / 4);
        }
    double sum = 0.0;
    for (std::uint32_t y = 0; y < 4; ++y) {
        EXPECT_FLOAT_EQ(map.table[y * 6 + 5].w, 1.0f) << "each row's conditional CDF ends at 1";
        for (std::uint32_t x = 0; x < 6; ++x) {
            glm::vec3 c = image.at(x, y);
            double expected = (0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b) * std::sin(pi * (y + 0.5) / 4) / total;
            double p = environment_texel_probability(map, x, y);
            EXPECT_NEAR(p, expected, 1e-6) << x << "," << y;
            sum += p;
            EXPECT_EQ(glm::vec3(map.table[y * 6 + x]), c) << "texels keep their radiance";
        }
    }
    EXPECT_NEAR(sum, 1.0, 1e-6);
    EXPECT_FLOAT_EQ(map.table[6 * 4 + 3].x, 1.0f) << "the marginal CDF ends at 1";
    EXPECT_EQ(environment_texel_probability(map, 2, 1), 0.0);
}

TEST(EnvironmentMap, BlackMapIsSampledUniformlyOverTheSphere)
{
    Image image(4, 2);
    EnvironmentMap map = pack_environment_map(image);
    // Rows by their share of solid angle (sin theta at the row centre), texels uniformly within a row.
    for (std::uint32_t y = 0; y < 2; ++y)
        for (std::uint32_t x = 0; x < 4; ++x)
            EXPECT_NEAR(environment_texel_probability(map, x, y), 1.0 / 8.0, 1e-6);
}

TEST(EnvironmentMap, UnreadableFileNamesIt)
{
    std::filesystem::path file = test::scratch_dir() / "sky.hdr";
    std::ofstream(file) << "not an image";
    try {
        load_environment_map(file);
        FAIL() << "no error";
    } catch (const ImageError& e) {
        EXPECT_NE(std::string(e.what()).find("sky.hdr"), std::string::npos) << e.what();
    }
}

TEST(PathMaterials, TransmissionWithoutAVolumeIsThinWalled)
{
    Material glass;
    glass.metallic = 0.0f;
    glass.transmission = 1.0f;
    EXPECT_NE(to_gpu_material(glass).flags.x & gpu::RS_MATERIAL_THIN_WALLED, 0u);
    glass.volume = true;
    EXPECT_EQ(to_gpu_material(glass).flags.x & gpu::RS_MATERIAL_THIN_WALLED, 0u);
    Material opaque;
    EXPECT_EQ(to_gpu_material(opaque).flags.x & gpu::RS_MATERIAL_THIN_WALLED, 0u);
}

TEST(PathMaterials, GltfVolumeWithThicknessMarksASolid)
{
    // KHR_materials_volume: thicknessFactor 0 (its default) is thin-walled, > 0 a volume.
    std::filesystem::path file = test::scratch_dir() / "volume.gltf";
    std::ofstream(file) << R"({"asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_materials_transmission", "KHR_materials_volume"],
        "materials": [
          {"extensions": {"KHR_materials_transmission": {"transmissionFactor": 1}, "KHR_materials_volume": {"thicknessFactor": 0.5}}},
          {"extensions": {"KHR_materials_transmission": {"transmissionFactor": 1}, "KHR_materials_volume": {}}},
          {"extensions": {"KHR_materials_transmission": {"transmissionFactor": 1}}}],
        "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0}, {"attributes": {"POSITION": 0}, "material": 1},
                                   {"attributes": {"POSITION": 0}, "material": 2}]}],
        "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0})";
    std::ostringstream warnings;
    Scene scene = load_gltf(file, warnings);
    ASSERT_EQ(scene.materials.size(), 3u);
    EXPECT_TRUE(scene.materials[0].volume);
    EXPECT_FALSE(scene.materials[1].volume);
    EXPECT_FALSE(scene.materials[2].volume);
}

// The integrators' optional stages (lib/scene_features.glsl) stay only where the scene has what they serve.
// Switched off wrongly, the GPU tests of textures, clear coats, volumes, environment maps, emitters and
// punctual lights would render those scenes wrong; switched on needlessly, lavapipe pays for them.
TEST(PathKernel, SpecializationKeepsOnlyTheStagesTheSceneUses)
{
    auto spec = [](const char* name) {
        std::ostringstream warnings;
        return pack_scene(load_scene(test::source_dir() / "scenes" / name, warnings));
    };
    auto stages = [](const PackedScene& p) {
        std::vector<std::uint32_t> v = integrator_specialization(p);
        return std::vector<std::uint32_t>(v.begin() + gpu::RS_SPEC_TEXTURES, v.begin() + gpu::RS_SPEC_NON_LAMBERT + 1);
    };
    //                                 textures clearcoat volumes env-map emitters punctual non-Lambert
    PackedScene cornell = spec("cornell-box.gltf");
    EXPECT_EQ(stages(cornell), (std::vector<std::uint32_t>{0, 0, 0, 0, 1, 1, 1})) << "emissive quads and a point light";
    EXPECT_EQ(stages(spec("whitted-1980.json")), (std::vector<std::uint32_t>{0, 0, 1, 0, 0, 1, 1})) << "a solid glass sphere";
    EXPECT_EQ(stages(spec("environment-spheres.json"))[gpu::RS_SPEC_ENVIRONMENT_MAP - gpu::RS_SPEC_TEXTURES], 1u);

    PackedScene p = cornell;
    p.textures.records.emplace_back();
    p.materials.back().clearcoat.x = 0.5f;
    p.materials.front().volume.w = 1.0f;
    EXPECT_EQ(stages(p), (std::vector<std::uint32_t>{1, 1, 1, 0, 1, 1, 1}));

    // Only materials without metal, transmission and specular layer (exactly base_color / pi) let the BSDF's
    // other lobes be compiled out; any one of the three brings them back.
    PackedScene lambert = cornell;
    for (gpu::Material& m : lambert.materials)
        m.pbr = glm::vec4(0.0f, m.pbr.y, 0.0f, 0.0f);
    const std::size_t non_lambert = gpu::RS_SPEC_NON_LAMBERT - gpu::RS_SPEC_TEXTURES;
    EXPECT_EQ(stages(lambert)[non_lambert], 0u);
    for (int lobe : {0, 2, 3}) { // metallic, specular, transmission
        PackedScene q = lambert;
        q.materials.back().pbr[lobe] = 0.25f;
        EXPECT_EQ(stages(q)[non_lambert], 1u) << "pbr component " << lobe;
    }
    // The traversal's own constants come first, as traversal_specialization gives them.
    std::vector<std::uint32_t> traversal = traversal_specialization(cornell.triangles, cornell.instancing.instances);
    std::vector<std::uint32_t> all = integrator_specialization(cornell);
    EXPECT_TRUE(std::equal(traversal.begin(), traversal.begin() + gpu::RS_SPEC_TEXTURES, all.begin()));
}

} // namespace
} // namespace rs
