// The glTF material extensions KHR_materials_volume and KHR_materials_clearcoat from file to GPU record
// (host/scene/gltf_loader.cpp, material.cpp, packed/texture_packing.cpp), and how the loader treats
// extensions it does not know: optional ones warned once each wherever the file names them, required ones
// a one-line error naming the extension.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>
#include <stb_image_write.h>

#include "packed/texture_packing.h"
#include "scene/gltf_loader.h"
#include "scene/material.h"
#include "scene/scene_error.h"
#include "support/test_support.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace rs {
namespace {

// One triangle with TEXCOORD_0 and TEXCOORD_1, material 0 from `materials`.
json triangle_document(const json& materials)
{
    const float positions[] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const float uv[] = {0, 0, 1, 0, 0, 1};
    std::vector<unsigned char> bin(sizeof positions + sizeof uv);
    std::memcpy(bin.data(), positions, sizeof positions);
    std::memcpy(bin.data() + sizeof positions, uv, sizeof uv);
    return {{"asset", {{"version", "2.0"}}},
            {"buffers", {{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + test::base64(bin)}}}},
            {"bufferViews",
             {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", sizeof positions}},
              {{"buffer", 0}, {"byteOffset", sizeof positions}, {"byteLength", sizeof uv}}}},
            {"accessors",
             {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}, {"min", {0, 0, 0}}, {"max", {1, 1, 0}}},
              {{"bufferView", 1}, {"componentType", 5126}, {"count", 3}, {"type", "VEC2"}}}},
            {"meshes",
             {{{"primitives", {{{"attributes", {{"POSITION", 0}, {"TEXCOORD_0", 1}, {"TEXCOORD_1", 1}}}, {"material", 0}}}}}}},
            {"nodes", {{{"mesh", 0}}}},
            {"scenes", {{{"nodes", {0}}}}},
            {"scene", 0},
            {"materials", materials}};
}

std::vector<unsigned char> png_1x1(std::uint8_t r, std::uint8_t g, std::uint8_t b)
{
    const std::uint8_t rgba[] = {r, g, b, 255};
    std::vector<unsigned char> out;
    stbi_write_png_to_func(
        [](void* context, void* data, int size) {
            auto* o = static_cast<std::vector<unsigned char>*>(context);
            o->insert(o->end(), static_cast<unsigned char*>(data), static_cast<unsigned char*>(data) + size);
        },
        &out, 1, 1, 4, rgba, 4);
    return out;
}

struct Loaded {
    Scene scene;
    std::string warnings;
};

fs::path write(const json& j, const std::string& name)
{
    fs::path path = test::scratch_dir() / name;
    std::ofstream(path) << j.dump();
    return path;
}

Loaded load(const json& j, const std::string& name)
{
    std::ostringstream warnings;
    Scene scene = load_gltf(write(j, name), warnings);
    return {std::move(scene), warnings.str()};
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }
std::size_t count(const std::string& text, const std::string& part)
{
    std::size_t n = 0;
    for (std::size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1))
        ++n;
    return n;
}

TEST(MaterialExtensions, VolumeIsReadAndPackedAsAnAbsorptionCoefficient)
{
    json materials = json::array({
        {{"extensions",
          {{"KHR_materials_transmission", {{"transmissionFactor", 1.0}}},
           {"KHR_materials_volume", {{"thicknessFactor", 0.2}, {"attenuationColor", {0.5, 0.25, 1.0}}, {"attenuationDistance", 2.0}}}}}},
        {{"extensions", {{"KHR_materials_transmission", {{"transmissionFactor", 1.0}}}, {"KHR_materials_volume", json::object()}}}},
    });
    json j = triangle_document(materials);
    j["extensionsUsed"] = {"KHR_materials_transmission", "KHR_materials_volume"};
    Loaded l = load(j, "volume.gltf");
    EXPECT_TRUE(l.warnings.empty()) << l.warnings;
    ASSERT_GE(l.scene.materials.size(), 2u);
    const Material& v = l.scene.materials[0];
    EXPECT_TRUE(v.volume);
    EXPECT_FLOAT_EQ(v.thickness, 0.2f);
    EXPECT_FLOAT_EQ(v.attenuation_distance, 2.0f);
    gpu::Material g = to_gpu_material(v);
    // sigma_a = -ln(c) / d: white light keeps c after d (Beer-Lambert).
    EXPECT_NEAR(g.volume.x, std::log(2.0) / 2.0, 1e-6);
    EXPECT_NEAR(g.volume.y, std::log(4.0) / 2.0, 1e-6);
    EXPECT_EQ(g.volume.z, 0.0f);
    EXPECT_FLOAT_EQ(g.volume.w, 0.2f);
    EXPECT_EQ(g.flags.x & gpu::RS_MATERIAL_THIN_WALLED, 0u);

    // The extension's defaults: thickness 0 is thin-walled (no volume, no absorption), attenuation none.
    const Material& thin = l.scene.materials[1];
    EXPECT_FALSE(thin.volume);
    EXPECT_EQ(thin.attenuation_distance, std::numeric_limits<float>::infinity());
    gpu::Material t = to_gpu_material(thin);
    EXPECT_EQ(t.volume, glm::vec4(0.0f));
    EXPECT_NE(t.flags.x & gpu::RS_MATERIAL_THIN_WALLED, 0u);
}

TEST(MaterialExtensions, VolumeEdgeCases)
{
    // A black channel absorbs everything (a finite coefficient: 0 length stays lossless, not NaN); an infinite
    // distance absorbs nothing; a distance <= 0 is against the extension and warned about.
    Material m;
    m.volume = true;
    m.thickness = 1.0f;
    m.attenuation_color = glm::vec3(0.0f, 1.0f, 0.5f);
    m.attenuation_distance = 1.0f;
    glm::vec4 r = volume_record(m);
    EXPECT_EQ(r.x, max_absorption);
    EXPECT_EQ(r.y, 0.0f);
    EXPECT_NEAR(r.z, std::log(2.0), 1e-6);
    m.attenuation_distance = std::numeric_limits<float>::infinity();
    EXPECT_EQ(volume_record(m), glm::vec4(0, 0, 0, 1));

    json materials = json::array({{{"extensions",
                                    {{"KHR_materials_volume", {{"thicknessFactor", 1.0}, {"attenuationDistance", -3.0}}}}}}});
    Loaded l = load(triangle_document(materials), "bad-distance.gltf");
    EXPECT_TRUE(contains(l.warnings, "materials[0].extensions.KHR_materials_volume.attenuationDistance")) << l.warnings;
    EXPECT_EQ(l.scene.materials[0].attenuation_distance, std::numeric_limits<float>::infinity());
}

TEST(MaterialExtensions, ClearcoatFactorsAndTexturesAreReadAndPacked)
{
    json materials = json::array({
        {{"extensions",
          {{"KHR_materials_clearcoat",
            {{"clearcoatFactor", 0.7},
             {"clearcoatRoughnessFactor", 0.3},
             {"clearcoatTexture", {{"index", 0}}},
             {"clearcoatRoughnessTexture", {{"index", 1}, {"texCoord", 1}}},
             {"clearcoatNormalTexture",
              {{"index", 0}, {"scale", 0.5}, {"extensions", {{"KHR_texture_transform", {{"scale", {2.0, 4.0}}}}}}}}}}}}},
        {{"extensions", {{"KHR_materials_clearcoat", json::object()}}}},
    });
    json j = triangle_document(materials);
    j["extensionsUsed"] = {"KHR_materials_clearcoat", "KHR_texture_transform"};
    j["images"] = {{{"uri", "data:image/png;base64," + test::base64(png_1x1(200, 100, 50))}},
                   {{"uri", "data:image/png;base64," + test::base64(png_1x1(10, 20, 30))}}};
    j["textures"] = {{{"source", 0}}, {{"source", 1}}};
    Loaded l = load(j, "clearcoat.gltf");
    EXPECT_TRUE(l.warnings.empty()) << l.warnings;
    const Material& c = l.scene.materials[0];
    EXPECT_FLOAT_EQ(c.clearcoat, 0.7f);
    EXPECT_FLOAT_EQ(c.clearcoat_roughness, 0.3f);
    ASSERT_TRUE(c.clearcoat_texture.present());
    ASSERT_TRUE(c.clearcoat_roughness_texture.present());
    ASSERT_TRUE(c.clearcoat_normal_texture.present());
    EXPECT_EQ(c.clearcoat_roughness_texture.texcoord, 1u);
    EXPECT_FLOAT_EQ(c.clearcoat_normal_texture.scale, 0.5f);
    EXPECT_FLOAT_EQ(c.clearcoat_normal_texture.transform[0][0], 2.0f);
    EXPECT_FLOAT_EQ(c.clearcoat_normal_texture.transform[1][1], 4.0f);
    // Data textures: stored as they are (200 stays 200, not decoded from sRGB).
    const Texture& t = l.scene.textures[std::size_t(c.clearcoat_texture.texture)];
    EXPECT_EQ(t.rgba[0], 200);

    // The defaults: factor 0 (no coat), roughness 0.
    EXPECT_EQ(l.scene.materials[1].clearcoat, 0.0f);
    EXPECT_EQ(l.scene.materials[1].clearcoat_roughness, 0.0f);

    std::vector<gpu::Material> gpu_materials;
    for (const Material& m : l.scene.materials)
        gpu_materials.push_back(to_gpu_material(m));
    EXPECT_EQ(gpu_materials[0].clearcoat, glm::vec4(0.7f, 0.3f, 0.0f, 0.0f));
    PackedTextures packed = pack_textures(l.scene, gpu_materials);
    const glm::uvec4 cc = gpu_materials[0].clearcoat_textures;
    ASSERT_LT(cc.x, packed.records.size());
    ASSERT_LT(cc.y, packed.records.size());
    ASSERT_LT(cc.z, packed.records.size());
    EXPECT_NE(packed.records[cc.y].image.w & gpu::RS_TEXTURE_TEXCOORD_1, 0u);
    EXPECT_FLOAT_EQ(packed.records[cc.z].transform_u.w, 0.5f); // the normal map's scale
    EXPECT_EQ(gpu_materials[1].clearcoat_textures, glm::uvec4(gpu::RS_TEXTURE_NONE));
}

TEST(MaterialExtensions, UnknownExtensionsAreWarnedOnceEachWhereverTheyAppear)
{
    // Declared twice, used on two materials and a node, and one only used, never declared: one warning each.
    json materials = json::array({
        {{"extensions", {{"KHR_materials_sheen", json::object()}, {"KHR_materials_clearcoat", json::object()}}}},
        {{"extensions", {{"KHR_materials_sheen", json::object()}, {"EXT_undeclared_thing", json::object()}}}},
    });
    json j = triangle_document(materials);
    j["nodes"][0]["extensions"] = {{"KHR_materials_sheen", json::object()}};
    j["extensionsUsed"] = {"KHR_materials_sheen", "KHR_materials_clearcoat", "KHR_materials_sheen"};
    Loaded l = load(j, "unknown.gltf");
    EXPECT_EQ(count(l.warnings, "\n"), 2u) << l.warnings;
    EXPECT_EQ(count(l.warnings, "KHR_materials_sheen"), 1u) << l.warnings;
    EXPECT_EQ(count(l.warnings, "EXT_undeclared_thing"), 1u) << l.warnings;
    EXPECT_FALSE(contains(l.warnings, "KHR_materials_clearcoat")) << l.warnings;
}

TEST(MaterialExtensions, RequiredExtensionsWeCannotHonourAreOneLineErrors)
{
    json j = triangle_document(json::array({json::object()}));
    j["extensionsUsed"] = {"KHR_materials_volume", "KHR_materials_clearcoat", "EXT_meshopt_compression"};
    j["extensionsRequired"] = {"KHR_materials_volume", "KHR_materials_clearcoat", "EXT_meshopt_compression"};
    fs::path path = write(j, "required.gltf");
    std::string message;
    try {
        std::ostringstream warnings;
        load_gltf(path, warnings);
    } catch (const SceneError& e) {
        message = e.what();
    }
    EXPECT_EQ(message, path.string() + ": extensionsRequired: extension EXT_meshopt_compression is not supported");

    // Required extensions raystack supports load.
    j["extensionsUsed"] = {"KHR_materials_volume", "KHR_materials_clearcoat"};
    j["extensionsRequired"] = {"KHR_materials_volume", "KHR_materials_clearcoat"};
    Loaded l = load(j, "required-supported.gltf");
    EXPECT_TRUE(l.warnings.empty()) << l.warnings;
}

TEST(MaterialExtensions, SupportedListIsTheDocumentedOne)
{
    // docs/materials.md lists the supported extensions; a file that uses each of them loads without a warning.
    json j = triangle_document(json::array({json::object()}));
    j["extensionsUsed"] = {"KHR_lights_punctual",        "KHR_materials_emissive_strength", "KHR_materials_specular",
                           "KHR_materials_ior",          "KHR_materials_transmission",      "KHR_materials_volume",
                           "KHR_materials_clearcoat",    "KHR_texture_transform"};
    j["extensionsRequired"] = j["extensionsUsed"];
    Loaded l = load(j, "supported.gltf");
    EXPECT_TRUE(l.warnings.empty()) << l.warnings;
}

} // namespace
} // namespace rs
