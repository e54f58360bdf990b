// glTF 2.0 images, samplers and textures (3.8) into rs::Texture, and textureInfo objects with
// KHR_texture_transform into rs::TextureRef. Used by gltf_loader.cpp.
//
//  * Images (3.8.3): PNG and JPEG, decoded by stb_image when tinygltf reads the file (decode_gltf_image is
//    its image-loader callback), from data URIs, external files or bufferViews (.glb). An image that is
//    missing or cannot be decoded is a warning; textures that use it are dropped (the material keeps its
//    factors).
//  * Samplers (3.8.4): wrapS / wrapT REPEAT, CLAMP_TO_EDGE, MIRRORED_REPEAT; magFilter NEAREST or LINEAR.
//    minFilter is not used: there are no mip levels yet (docs/textures.md).
//  * Colour textures (baseColor, emissive) are sRGB-encoded (3.9.2, 3.9.5) and decoded to linear here, with
//    the exact IEC 61966-2-1 curve, before being rounded to 8 bits; data textures (metallicRoughness,
//    normal, occlusion) are used as stored.
//  * KHR_texture_transform: offset, rotation, scale as the matrix T * R * S of the extension's text, and its
//    texCoord override.
#pragma once

#include <cstdint>
#include <map>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include <tiny_gltf.h>

#include "scene/scene.h"

namespace rs {

// tinygltf::LoadImageDataFunction: decodes to 8-bit RGBA; on failure warns and leaves image->image empty
// (returning true, so that the rest of the file still loads).
bool decode_gltf_image(tinygltf::Image* image, int image_index, std::string* error, std::string* warning, int req_width,
                       int req_height, const unsigned char* bytes, int size, void* user);

// sRGB transfer function, decoded: an encoded value in [0, 1] to linear (IEC 61966-2-1).
float srgb_to_linear(float encoded);

// KHR_texture_transform's matrix T(offset) * R(rotation) * S(scale) acting on (u, v, 1), where R's columns
// are (cos, -sin) and (sin, cos): u' = cos u + sin v, v' = -sin u + cos v. Checked against Khronos'
// TextureTransformTest model (assimp-testmodels' glTF2/textureTransform), whose markers tell the two
// rotation directions apart: with the other sign its rotated arrow points at the "wrong direction" marker.
glm::mat3 texture_transform(glm::vec2 offset, float rotation, glm::vec2 scale);

class GltfTextures {
public:
    GltfTextures(const tinygltf::Model& model, std::string file, std::ostream& warnings, std::vector<Texture>& textures);

    // A reference to model.textures[index] (-1: none) with the textureInfo's texCoord and extensions;
    // `place` names the textureInfo for warnings. An unusable texture gives an absent reference.
    TextureRef reference(int index, int texcoord, const tinygltf::ExtensionMap& extensions, bool srgb, float scale,
                         const std::string& place);

private:
    std::int32_t texture(std::size_t index, bool srgb, const std::string& place);
    void warn(const std::string& line) const { warnings_ << file_ << ": " << line << '\n'; }

    const tinygltf::Model& model_;
    std::string file_;
    std::ostream& warnings_;
    std::vector<Texture>& textures_;
    std::map<std::pair<std::size_t, bool>, std::int32_t> cache_; // (glTF texture, sRGB) -> Scene::textures index
    bool warned_texcoord_ = false;
};

} // namespace rs
