#include "packed/texture_packing.h"

#include "packed/mip_chain.h"

#include <cstring>
#include <limits>

namespace rs {
namespace {

std::uint32_t wrap_bits(Texture::Wrap w)
{
    switch (w) {
    case Texture::Wrap::clamp: return gpu::RS_TEXTURE_WRAP_CLAMP;
    case Texture::Wrap::mirror: return gpu::RS_TEXTURE_WRAP_MIRROR;
    default: return gpu::RS_TEXTURE_WRAP_REPEAT;
    }
}

} // namespace

gpu::TextureRecord to_texture_record(const TextureRef& ref, const Texture& texture, std::uint32_t first_texel)
{
    gpu::TextureRecord r{};
    std::uint32_t flags = wrap_bits(texture.wrap_s) << gpu::RS_TEXTURE_WRAP_S_SHIFT |
                          wrap_bits(texture.wrap_t) << gpu::RS_TEXTURE_WRAP_T_SHIFT;
    if (texture.nearest)
        flags |= gpu::RS_TEXTURE_NEAREST;
    if (ref.texcoord == 1)
        flags |= gpu::RS_TEXTURE_TEXCOORD_1;
    flags |= mip_level_count(texture.width, texture.height) << gpu::RS_TEXTURE_LEVELS_SHIFT;
    r.image = glm::uvec4(first_texel, texture.width, texture.height, flags);
    // glm::mat3 is column-major: row k of the transform is (m[0][k], m[1][k], m[2][k]).
    const glm::mat3& m = ref.transform;
    r.transform_u = glm::vec4(m[0][0], m[1][0], m[2][0], ref.scale);
    r.transform_v = glm::vec4(m[0][1], m[1][1], m[2][1], 0.0f);
    return r;
}

PackedTextures pack_textures(const Scene& scene, std::vector<gpu::Material>& materials)
{
    PackedTextures packed;
    constexpr std::uint32_t unplaced = std::numeric_limits<std::uint32_t>::max();
    std::vector<std::uint32_t> first_texel(scene.textures.size(), unplaced);
    auto record = [&](const TextureRef& ref) -> std::uint32_t {
        if (!ref.present() || std::size_t(ref.texture) >= scene.textures.size())
            return gpu::RS_TEXTURE_NONE;
        const Texture& t = scene.textures[std::size_t(ref.texture)];
        const std::size_t n = std::size_t(t.width) * t.height;
        if (n == 0 || t.rgba.size() != 4 * n)
            return gpu::RS_TEXTURE_NONE;
        std::uint32_t& first = first_texel[std::size_t(ref.texture)];
        if (first == unplaced) {
            first = std::uint32_t(packed.texels.size());
            const std::vector<std::uint32_t> chain = build_mip_chain(t); // every level, level 0 first
            packed.texels.insert(packed.texels.end(), chain.begin(), chain.end());
        }
        packed.records.push_back(to_texture_record(ref, t, first));
        return std::uint32_t(packed.records.size() - 1);
    };
    for (std::size_t i = 0; i < materials.size(); ++i) {
        materials[i].textures = glm::uvec4(gpu::RS_TEXTURE_NONE);
        materials[i].clearcoat_textures = glm::uvec4(gpu::RS_TEXTURE_NONE);
        if (i >= scene.materials.size())
            continue;
        const Material& m = scene.materials[i];
        // One statement each: the order of records must not depend on the order arguments are evaluated in.
        materials[i].textures.x = record(m.base_color_texture);
        materials[i].textures.y = record(m.metallic_roughness_texture);
        materials[i].textures.z = record(m.normal_texture);
        materials[i].textures.w = record(m.emissive_texture);
        materials[i].clearcoat_textures.x = record(m.clearcoat_texture);
        materials[i].clearcoat_textures.y = record(m.clearcoat_roughness_texture);
        materials[i].clearcoat_textures.z = record(m.clearcoat_normal_texture);
        materials[i].clearcoat_textures.w = record(m.transmission_texture);
    }
    return packed;
}

} // namespace rs
