#include "scene/gltf_textures.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <stb_image.h>

namespace rs {
namespace {

std::string item(std::string_view array, std::size_t index) { return std::string(array) + "[" + std::to_string(index) + "]"; }

const tinygltf::Value* find_extension(const tinygltf::ExtensionMap& extensions, const char* name)
{
    auto it = extensions.find(name);
    return it == extensions.end() ? nullptr : &it->second;
}

// 3.8.4.2 sampler wrap modes as WebGL enums.
Texture::Wrap wrap_mode(int mode)
{
    switch (mode) {
    case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE: return Texture::Wrap::clamp;
    case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT: return Texture::Wrap::mirror;
    default: return Texture::Wrap::repeat;
    }
}

bool numbers(const tinygltf::Value& object, const char* key, float* out, int n)
{
    if (!object.Has(key))
        return false;
    const tinygltf::Value& v = object.Get(key);
    if (!v.IsArray() || v.ArrayLen() != std::size_t(n))
        return false;
    for (int i = 0; i < n; ++i) {
        if (!v.Get(i).IsNumber())
            return false;
        out[i] = static_cast<float>(v.Get(i).GetNumberAsDouble());
    }
    return true;
}

} // namespace

bool decode_gltf_image(tinygltf::Image* image, int image_index, std::string*, std::string* warning, int, int,
                       const unsigned char* bytes, int size, void*)
{
    image->image.clear();
    image->width = image->height = 0;
    int w = 0, h = 0, channels = 0;
    // Always 4 channels: a grey or grey-alpha PNG expands to RGBA as 3.8.3 asks (R = G = B = grey).
    stbi_uc* data = bytes && size > 0 ? stbi_load_from_memory(bytes, size, &w, &h, &channels, 4) : nullptr;
    if (!data) {
        if (warning)
            *warning += "images[" + std::to_string(image_index) + "]" + (image->name.empty() ? "" : " (" + image->name + ")") +
                        ": cannot decode the image (" + (stbi_failure_reason() ? stbi_failure_reason() : "no data") +
                        "); dropping the textures that use it\n";
        return true;
    }
    image->width = w;
    image->height = h;
    image->component = 4;
    image->bits = 8;
    image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    image->image.assign(data, data + std::size_t(w) * std::size_t(h) * 4);
    stbi_image_free(data);
    return true;
}

float srgb_to_linear(float c)
{
    // IEC 61966-2-1: linear segment near black, then the 2.4 power curve.
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

glm::mat3 texture_transform(glm::vec2 offset, float rotation, glm::vec2 scale)
{
    const float c = std::cos(rotation), s = std::sin(rotation);
    glm::mat3 t(1.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f, offset.x, offset.y, 1.0f);
    glm::mat3 r(c, -s, 0.0f, s, c, 0.0f, 0.0f, 0.0f, 1.0f);
    glm::mat3 sc(scale.x, 0.0f, 0.0f, 0.0f, scale.y, 0.0f, 0.0f, 0.0f, 1.0f);
    return t * r * sc;
}

GltfTextures::GltfTextures(const tinygltf::Model& model, std::string file, std::ostream& warnings, std::vector<Texture>& textures)
    : model_(model), file_(std::move(file)), warnings_(warnings), textures_(textures)
{
}

TextureRef GltfTextures::reference(int index, int texcoord, const tinygltf::ExtensionMap& extensions, bool srgb, float scale,
                                   const std::string& place)
{
    TextureRef ref;
    if (index < 0)
        return ref;
    if (std::size_t(index) >= model_.textures.size()) {
        warn(place + ".index: texture " + std::to_string(index) + " out of range (the file has " +
             std::to_string(model_.textures.size()) + " textures); ignoring the texture");
        return ref;
    }
    ref.scale = scale;
    if (const tinygltf::Value* e = find_extension(extensions, "KHR_texture_transform"); e && e->IsObject()) {
        glm::vec2 offset(0.0f), sc(1.0f);
        float rotation = 0.0f;
        numbers(*e, "offset", &offset.x, 2);
        numbers(*e, "scale", &sc.x, 2);
        if (e->Has("rotation") && e->Get("rotation").IsNumber())
            rotation = static_cast<float>(e->Get("rotation").GetNumberAsDouble());
        ref.transform = texture_transform(offset, rotation, sc);
        if (e->Has("texCoord") && e->Get("texCoord").IsNumber())
            texcoord = e->Get("texCoord").GetNumberAsInt();
    }
    if (texcoord < 0 || texcoord > 1) {
        if (!warned_texcoord_)
            warn(place + ": TEXCOORD_" + std::to_string(texcoord) + " is not supported (only sets 0 and 1); ignoring the texture");
        warned_texcoord_ = true;
        return ref;
    }
    ref.texcoord = std::uint32_t(texcoord);
    ref.texture = texture(std::size_t(index), srgb, place);
    return ref;
}

std::int32_t GltfTextures::texture(std::size_t index, bool srgb, const std::string& place)
{
    auto key = std::make_pair(index, srgb);
    if (auto it = cache_.find(key); it != cache_.end())
        return it->second;
    std::int32_t& slot = cache_[key];
    slot = -1;
    const tinygltf::Texture& t = model_.textures[index];
    const std::string tplace = item("textures", index);
    if (t.source < 0 || std::size_t(t.source) >= model_.images.size()) {
        warn(place + ": " + tplace + " has no usable source image; ignoring the texture");
        return slot;
    }
    const tinygltf::Image& image = model_.images[std::size_t(t.source)];
    const std::size_t texels = std::size_t(std::max(image.width, 0)) * std::size_t(std::max(image.height, 0));
    if (texels == 0 || image.component != 4 || image.bits != 8 || image.image.size() != 4 * texels) {
        // decode_gltf_image or tinygltf already said why (missing file, undecodable bytes).
        warn(place + ": " + item("images", std::size_t(t.source)) + " was not decoded; ignoring the texture");
        return slot;
    }
    Texture out;
    out.name = image.name.empty() ? (image.uri.empty() || image.uri.starts_with("data:") ? tplace : image.uri) : image.name;
    out.width = std::uint32_t(image.width);
    out.height = std::uint32_t(image.height);
    out.rgba = image.image;
    if (srgb) {
        // 3.9.2: colour textures are sRGB-encoded; alpha is linear.
        std::uint8_t table[256];
        for (int v = 0; v < 256; ++v)
            table[v] = std::uint8_t(std::lround(255.0f * srgb_to_linear(float(v) / 255.0f)));
        for (std::size_t i = 0; i < out.rgba.size(); ++i)
            if (i % 4 != 3)
                out.rgba[i] = table[out.rgba[i]];
    }
    if (t.sampler >= 0 && std::size_t(t.sampler) < model_.samplers.size()) {
        const tinygltf::Sampler& s = model_.samplers[std::size_t(t.sampler)];
        out.wrap_s = wrap_mode(s.wrapS);
        out.wrap_t = wrap_mode(s.wrapT);
        out.nearest = s.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST;
    }
    slot = std::int32_t(textures_.size());
    textures_.push_back(std::move(out));
    return slot;
}

} // namespace rs
