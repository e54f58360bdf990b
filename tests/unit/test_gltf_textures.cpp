// glTF textures (host/scene/gltf_textures.h): images decoded from data URIs, external files and .glb
// bufferViews, sRGB decoding, samplers, texture coordinate sets, KHR_texture_transform, and their packing
// for the GPU (host/packed/texture_packing.h). The PNGs are written here with stb_image_write.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <stb_image_write.h>

#include "packed/texture_packing.h"
#include "scene/gltf_loader.h"
#include "scene/gltf_textures.h"
#include "support/test_support.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace rs {
namespace {

using test::base64;

std::vector<unsigned char> png(int w, int h, const std::vector<unsigned char>& rgba)
{
    std::vector<unsigned char> out;
    stbi_write_png_to_func(
        [](void* context, void* data, int size) {
            auto* o = static_cast<std::vector<unsigned char>*>(context);
            o->insert(o->end(), static_cast<unsigned char*>(data), static_cast<unsigned char*>(data) + size);
        },
        &out, w, h, 4, rgba.data(), w * 4);
    return out;
}

// The 2x2 test image: red-ish, green-ish / blue-ish, grey, with distinct alphas.
const std::vector<unsigned char> image_2x2 = {255, 0, 0, 255, 0, 128, 0, 200, 0, 0, 64, 100, 128, 128, 128, 50};

// A unit quad in the z = 0 plane with TEXCOORD_0 = (x, 1 - y) and TEXCOORD_1 = (2x, 2y), one material.
json quad_document(const json& material, const json& images, const json& textures, const json& samplers)
{
    const float positions[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    const float uv0[] = {0, 1, 1, 1, 1, 0, 0, 0};
    const float uv1[] = {0, 0, 2, 0, 2, 2, 0, 2};
    const std::uint16_t indices[] = {0, 1, 2, 0, 2, 3};
    std::vector<unsigned char> bin(sizeof positions + sizeof uv0 + sizeof uv1 + sizeof indices);
    std::memcpy(bin.data(), positions, sizeof positions);
    std::memcpy(bin.data() + 48, uv0, sizeof uv0);
    std::memcpy(bin.data() + 80, uv1, sizeof uv1);
    std::memcpy(bin.data() + 112, indices, sizeof indices);
    json j = {{"asset", {{"version", "2.0"}}},
              {"buffers", {{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}}}},
              {"bufferViews",
               {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}},
                {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 32}},
                {{"buffer", 0}, {"byteOffset", 80}, {"byteLength", 32}},
                {{"buffer", 0}, {"byteOffset", 112}, {"byteLength", 12}}}},
              {"accessors",
               {{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}, {"min", {0, 0, 0}}, {"max", {1, 1, 0}}},
                {{"bufferView", 1}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}},
                {{"bufferView", 2}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}},
                {{"bufferView", 3}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}}},
              {"meshes",
               {{{"primitives",
                  {{{"attributes", {{"POSITION", 0}, {"TEXCOORD_0", 1}, {"TEXCOORD_1", 2}}}, {"indices", 3}, {"material", 0}}}}}}},
              {"nodes", {{{"mesh", 0}}}},
              {"scenes", {{{"nodes", {0}}}}},
              {"scene", 0},
              {"materials", {material}}};
    if (!images.is_null())
        j["images"] = images;
    if (!textures.is_null())
        j["textures"] = textures;
    if (!samplers.is_null())
        j["samplers"] = samplers;
    return j;
}

json data_uri_image(const std::vector<unsigned char>& bytes) { return {{"uri", "data:image/png;base64," + base64(bytes)}}; }

struct Loaded {
    Scene scene;
    std::string warnings;
};

Loaded load(const json& j, const std::string& name, fs::path dir = {})
{
    fs::path path = (dir.empty() ? test::scratch_dir() : dir) / name;
    std::ofstream(path) << j.dump();
    std::ostringstream warnings;
    Scene scene = load_gltf(path, warnings);
    return {std::move(scene), warnings.str()};
}

std::uint8_t linear8(std::uint8_t srgb) { return std::uint8_t(std::lround(255.0 * std::pow((srgb / 255.0 + 0.055) / 1.055, 2.4))); }

TEST(GltfTextures, SrgbCurveMatchesTheStandard)
{
    EXPECT_FLOAT_EQ(srgb_to_linear(0.0f), 0.0f);
    EXPECT_FLOAT_EQ(srgb_to_linear(1.0f), 1.0f);
    EXPECT_NEAR(srgb_to_linear(0.04f), 0.04f / 12.92f, 1e-7f);                      // the linear segment
    EXPECT_NEAR(srgb_to_linear(0.5f), 0.2140411f, 1e-6f);                            // ((0.555) / 1.055)^2.4
    EXPECT_NEAR(srgb_to_linear(128.0f / 255.0f), 0.2158605f, 1e-6f);
}

TEST(GltfTextures, BaseColorIsDecodedToLinearAndDataTexturesAreNot)
{
    json material = {{"pbrMetallicRoughness",
                      {{"baseColorTexture", {{"index", 0}}}, {"metallicRoughnessTexture", {{"index", 0}, {"texCoord", 1}}}}},
                     {"normalTexture", {{"index", 0}, {"scale", 0.5}}},
                     {"occlusionTexture", {{"index", 0}, {"strength", 0.25}}}};
    Loaded l = load(quad_document(material, json::array({data_uri_image(png(2, 2, image_2x2))}), json::array({{{"source", 0}}}), nullptr), "tex_srgb.gltf");
    EXPECT_EQ(l.warnings, "");
    ASSERT_EQ(l.scene.textures.size(), 2u); // one image, used as sRGB colour and as linear data
    const Material& m = l.scene.materials[0];
    ASSERT_TRUE(m.base_color_texture.present());
    ASSERT_TRUE(m.metallic_roughness_texture.present());
    EXPECT_NE(m.base_color_texture.texture, m.metallic_roughness_texture.texture);
    EXPECT_EQ(m.normal_texture.texture, m.metallic_roughness_texture.texture);
    EXPECT_EQ(m.occlusion_texture.texture, m.metallic_roughness_texture.texture);
    EXPECT_FLOAT_EQ(m.normal_texture.scale, 0.5f);
    EXPECT_FLOAT_EQ(m.occlusion_texture.scale, 0.25f);
    EXPECT_EQ(m.base_color_texture.texcoord, 0u);
    EXPECT_EQ(m.metallic_roughness_texture.texcoord, 1u);

    const Texture& colour = l.scene.textures[std::size_t(m.base_color_texture.texture)];
    const Texture& data = l.scene.textures[std::size_t(m.metallic_roughness_texture.texture)];
    ASSERT_EQ(colour.width, 2u);
    ASSERT_EQ(colour.height, 2u);
    ASSERT_EQ(colour.rgba.size(), 16u);
    for (std::size_t i = 0; i < 16; ++i) {
        EXPECT_EQ(data.rgba[i], image_2x2[i]) << i;
        // Alpha is linear in glTF (3.9.2); colour channels are decoded.
        EXPECT_EQ(colour.rgba[i], i % 4 == 3 ? image_2x2[i] : linear8(image_2x2[i])) << i;
    }
    EXPECT_EQ(colour.rgba[5], 55); // sRGB 128 -> linear 0.2159 -> 55
    // Default sampler: repeat, bilinear.
    EXPECT_EQ(colour.wrap_s, Texture::Wrap::repeat);
    EXPECT_FALSE(colour.nearest);
}

TEST(GltfTextures, TexcoordSetsReachTheMeshAndTheFlattenedTriangles)
{
    json material = {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}};
    Loaded l = load(quad_document(material, json::array({data_uri_image(png(2, 2, image_2x2))}), json::array({{{"source", 0}}}), nullptr), "tex_uv.gltf");
    ASSERT_EQ(l.scene.meshes.size(), 1u);
    const Mesh& mesh = l.scene.meshes[0];
    ASSERT_EQ(mesh.texcoords0.size(), mesh.positions.size());
    ASSERT_EQ(mesh.texcoords1.size(), mesh.positions.size());
    TriangleSoup soup = flatten(l.scene);
    ASSERT_EQ(soup.texcoords0.size(), soup.positions.size());
    for (std::size_t i = 0; i < soup.positions.size(); ++i) {
        glm::vec3 p = soup.positions[i];
        EXPECT_EQ(soup.texcoords0[i], glm::vec2(p.x, 1.0f - p.y)) << i;
        EXPECT_EQ(soup.texcoords1[i], glm::vec2(2.0f * p.x, 2.0f * p.y)) << i;
    }
}

TEST(GltfTextures, SamplersGiveWrapModesAndFilters)
{
    json material = {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}, {"emissiveTexture", {{"index", 1}}}};
    json samplers = {{{"wrapS", 33071}, {"wrapT", 33648}, {"magFilter", 9728}}, {{"wrapS", 33648}, {"wrapT", 10497}}};
    json textures = {{{"source", 0}, {"sampler", 0}}, {{"source", 0}, {"sampler", 1}}};
    Loaded l = load(quad_document(material, json::array({data_uri_image(png(2, 2, image_2x2))}), textures, samplers), "tex_samplers.gltf");
    const Material& m = l.scene.materials[0];
    const Texture& a = l.scene.textures[std::size_t(m.base_color_texture.texture)];
    const Texture& b = l.scene.textures[std::size_t(m.emissive_texture.texture)];
    EXPECT_EQ(a.wrap_s, Texture::Wrap::clamp);
    EXPECT_EQ(a.wrap_t, Texture::Wrap::mirror);
    EXPECT_TRUE(a.nearest);
    EXPECT_EQ(b.wrap_s, Texture::Wrap::mirror);
    EXPECT_EQ(b.wrap_t, Texture::Wrap::repeat);
    EXPECT_FALSE(b.nearest);
}

TEST(GltfTextures, TextureTransformIsOffsetRotationScale)
{
    // Scale, rotate by pi/2, then offset: (u, v) = (1, 0) scaled by (2, 3) is (2, 0), rotated
    // (u' = cos u + sin v, v' = -sin u + cos v) is (0, -2), offset by (0.5, 0.25) is (0.5, -1.75).
    json material = {{"pbrMetallicRoughness",
                      {{"baseColorTexture",
                        {{"index", 0},
                         {"extensions",
                          {{"KHR_texture_transform",
                            {{"offset", {0.5, 0.25}}, {"rotation", 1.5707963267948966}, {"scale", {2, 3}}, {"texCoord", 1}}}}}}}}}};
    json j = quad_document(material, json::array({data_uri_image(png(2, 2, image_2x2))}), json::array({{{"source", 0}}}), nullptr);
    j["extensionsUsed"] = {"KHR_texture_transform"};
    Loaded l = load(j, "tex_transform.gltf");
    EXPECT_EQ(l.warnings, ""); // the extension is known
    const TextureRef& ref = l.scene.materials[0].base_color_texture;
    EXPECT_EQ(ref.texcoord, 1u); // the extension's texCoord overrides the textureInfo's
    glm::vec3 st = ref.transform * glm::vec3(1.0f, 0.0f, 1.0f);
    EXPECT_NEAR(st.x, 0.5f, 1e-6f);
    EXPECT_NEAR(st.y, -1.75f, 1e-6f);
    st = ref.transform * glm::vec3(0.0f, 1.0f, 1.0f); // (0, 3) rotated: (3, 0)
    EXPECT_NEAR(st.x, 3.5f, 1e-6f);
    EXPECT_NEAR(st.y, 0.25f, 1e-6f);

    // Packed: the two rows of the matrix, the TEXCOORD_1 bit, the texel offset.
    std::vector<gpu::Material> materials(1);
    PackedTextures packed = pack_textures(l.scene, materials);
    ASSERT_EQ(packed.records.size(), 1u);
    EXPECT_EQ(materials[0].textures, glm::uvec4(0u, gpu::RS_TEXTURE_NONE, gpu::RS_TEXTURE_NONE, gpu::RS_TEXTURE_NONE));
    const gpu::TextureRecord& r = packed.records[0];
    // 2 x 2 has two mip levels (shared/texture_layout.h).
    EXPECT_EQ(r.image, glm::uvec4(0u, 2u, 2u, gpu::RS_TEXTURE_TEXCOORD_1 | 2u << gpu::RS_TEXTURE_LEVELS_SHIFT));
    glm::vec3 h(1.0f, 0.0f, 1.0f);
    EXPECT_NEAR(glm::dot(glm::vec3(r.transform_u), h), 0.5f, 1e-6f);
    EXPECT_NEAR(glm::dot(glm::vec3(r.transform_v), h), -1.75f, 1e-6f);
    ASSERT_EQ(packed.texels.size(), 5u); // level 0 and its 1 x 1 mean
    const Texture& t = l.scene.textures[0];
    EXPECT_EQ(packed.texels[1], std::uint32_t(t.rgba[4]) | std::uint32_t(t.rgba[5]) << 8 | std::uint32_t(t.rgba[6]) << 16 |
                                    std::uint32_t(t.rgba[7]) << 24);
}

TEST(GltfTextures, PackingStoresATextureOnceAndFlagsSamplers)
{
    json material = {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}, {"metallicRoughnessTexture", {{"index", 1}}}}},
                     {"emissiveTexture", {{"index", 0}}}};
    json samplers = {{{"wrapS", 33071}, {"wrapT", 33648}, {"magFilter", 9728}}};
    json textures = {{{"source", 0}, {"sampler", 0}}, {{"source", 1}}};
    json images = json::array({data_uri_image(png(2, 2, image_2x2)), data_uri_image(png(1, 1, {1, 2, 3, 4}))});
    Loaded l = load(quad_document(material, images, textures, samplers), "tex_pack.gltf");
    std::vector<gpu::Material> materials(1);
    PackedTextures packed = pack_textures(l.scene, materials);
    ASSERT_EQ(packed.records.size(), 3u);
    EXPECT_EQ(packed.texels.size(), 6u); // the 2x2 colour texture once with its 1x1 level, the 1x1 data texture
    EXPECT_EQ(materials[0].textures.x, 0u);
    EXPECT_EQ(materials[0].textures.y, 1u);
    EXPECT_EQ(materials[0].textures.z, gpu::RS_TEXTURE_NONE);
    EXPECT_EQ(materials[0].textures.w, 2u);
    EXPECT_EQ(packed.records[0].image.x, packed.records[2].image.x);
    EXPECT_EQ(packed.records[0].image.w, gpu::RS_TEXTURE_WRAP_CLAMP << gpu::RS_TEXTURE_WRAP_S_SHIFT |
                                             gpu::RS_TEXTURE_WRAP_MIRROR << gpu::RS_TEXTURE_WRAP_T_SHIFT | gpu::RS_TEXTURE_NEAREST |
                                             2u << gpu::RS_TEXTURE_LEVELS_SHIFT);
    EXPECT_EQ(packed.records[1].image, glm::uvec4(5u, 1u, 1u, 1u << gpu::RS_TEXTURE_LEVELS_SHIFT));
    EXPECT_EQ(packed.texels[5], 0x04030201u);
}

// KHR_materials_transmission's transmissionTexture: linear data (its R multiplies transmissionFactor), with
// its texCoord, packed into the material record's clearcoat_textures.w.
TEST(GltfTextures, TransmissionTextureIsLinearAndPacked)
{
    json material = {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}},
                     {"extensions",
                      {{"KHR_materials_transmission", {{"transmissionFactor", 0.5}, {"transmissionTexture", {{"index", 0}, {"texCoord", 1}}}}}}}};
    json j = quad_document(material, json::array({data_uri_image(png(2, 2, image_2x2))}), json::array({{{"source", 0}}}), nullptr);
    j["extensionsUsed"] = {"KHR_materials_transmission"};
    Loaded l = load(j, "tex_transmission.gltf");
    EXPECT_EQ(l.warnings, "");
    const Material& m = l.scene.materials[0];
    EXPECT_FLOAT_EQ(m.transmission, 0.5f);
    ASSERT_TRUE(m.transmission_texture.present());
    EXPECT_EQ(m.transmission_texture.texcoord, 1u);
    ASSERT_NE(m.transmission_texture.texture, m.base_color_texture.texture); // data, not the sRGB colour copy
    const Texture& data = l.scene.textures[std::size_t(m.transmission_texture.texture)];
    for (std::size_t i = 0; i < 16; ++i)
        EXPECT_EQ(data.rgba[i], image_2x2[i]) << i;
    std::vector<gpu::Material> materials(1);
    PackedTextures packed = pack_textures(l.scene, materials);
    ASSERT_EQ(packed.records.size(), 2u);
    EXPECT_EQ(materials[0].textures.x, 0u);
    EXPECT_EQ(materials[0].clearcoat_textures.w, 1u);
    EXPECT_NE(packed.records[1].image.w & gpu::RS_TEXTURE_TEXCOORD_1, 0u);
}

TEST(GltfTextures, ExternalImageFileIsRead)
{
    fs::path dir = test::scratch_dir();
    std::vector<unsigned char> bytes = png(2, 2, image_2x2);
    std::ofstream(dir / "tex_external.png", std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    json material = {{"pbrMetallicRoughness", {{"metallicRoughnessTexture", {{"index", 0}}}}}};
    Loaded l = load(quad_document(material, json::array({{{"uri", "tex_external.png"}}}), json::array({{{"source", 0}}}), nullptr), "tex_external.gltf", dir);
    EXPECT_EQ(l.warnings, "");
    ASSERT_EQ(l.scene.textures.size(), 1u);
    EXPECT_EQ(l.scene.textures[0].rgba, image_2x2);
}

TEST(GltfTextures, MissingOrBrokenImagesAreWarningsAndDropTheTexture)
{
    json material = {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}, {"metallicRoughnessTexture", {{"index", 1}}}}}};
    json images = {{{"uri", "no_such_image.png"}}, {{"uri", "data:image/png;base64," + base64({1, 2, 3, 4, 5, 6, 7, 8})}}};
    Loaded l = load(quad_document(material, images, {{{"source", 0}}, {{"source", 1}}}, nullptr), "tex_broken.gltf");
    EXPECT_TRUE(l.scene.textures.empty());
    EXPECT_FALSE(l.scene.materials[0].base_color_texture.present());
    EXPECT_FALSE(l.scene.materials[0].metallic_roughness_texture.present());
    EXPECT_NE(l.warnings.find("no_such_image.png"), std::string::npos) << l.warnings;
    EXPECT_NE(l.warnings.find("cannot decode"), std::string::npos) << l.warnings;
    EXPECT_EQ(l.scene.triangle_count(), 2u);
}

TEST(GltfTextures, ImageInsideABinaryGlbBufferView)
{
    std::vector<unsigned char> image = png(2, 2, image_2x2);
    json material = {{"pbrMetallicRoughness", {{"metallicRoughnessTexture", {{"index", 0}}}}}};
    json j = quad_document(material, nullptr, json::array({{{"source", 0}}}), nullptr);
    // The same geometry bytes as quad_document's data URI, in the GLB's BIN chunk, followed by the PNG.
    std::vector<unsigned char> bin;
    const float positions[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    const float uv0[] = {0, 1, 1, 1, 1, 0, 0, 0};
    const float uv1[] = {0, 0, 2, 0, 2, 2, 0, 2};
    const std::uint16_t indices[] = {0, 1, 2, 0, 2, 3, 0, 0};
    for (auto [p, n] : {std::pair<const void*, std::size_t>{positions, 48}, {uv0, 32}, {uv1, 32}, {indices, 16}})
        bin.insert(bin.end(), static_cast<const unsigned char*>(p), static_cast<const unsigned char*>(p) + n);
    std::size_t image_offset = bin.size();
    bin.insert(bin.end(), image.begin(), image.end());
    while (bin.size() % 4)
        bin.push_back(0);
    j["buffers"] = {{{"byteLength", bin.size()}}};
    j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", image_offset}, {"byteLength", image.size()}});
    j["images"] = {{{"bufferView", 4}, {"mimeType", "image/png"}}};
    std::string text = j.dump();
    while (text.size() % 4)
        text += ' ';
    auto u32 = [](std::string& s, std::uint32_t v) { s.append(reinterpret_cast<const char*>(&v), 4); };
    std::string glb = "glTF";
    u32(glb, 2);
    u32(glb, std::uint32_t(12 + 8 + text.size() + 8 + bin.size()));
    u32(glb, std::uint32_t(text.size()));
    glb += "JSON" + text;
    u32(glb, std::uint32_t(bin.size()));
    glb += "BIN";
    glb += '\0';
    glb.append(reinterpret_cast<const char*>(bin.data()), bin.size());
    fs::path path = test::scratch_dir() / "tex_image.glb";
    std::ofstream(path, std::ios::binary) << glb;
    std::ostringstream warnings;
    Scene scene = load_gltf(path, warnings);
    EXPECT_EQ(warnings.str(), "");
    ASSERT_EQ(scene.textures.size(), 1u);
    EXPECT_EQ(scene.textures[0].rgba, image_2x2);
}

} // namespace
} // namespace rs
