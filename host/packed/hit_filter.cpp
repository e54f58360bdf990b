#include "packed/hit_filter.h"

#include <algorithm>
#include <cmath>

#include "shared/hit_filter.h"

namespace rs {
namespace {

int wrap_texel(int i, int n, std::uint32_t mode)
{
    if (mode == gpu::RS_TEXTURE_WRAP_CLAMP)
        return std::clamp(i, 0, n - 1);
    if (mode == gpu::RS_TEXTURE_WRAP_MIRROR) {
        const int period = 2 * n;
        const int m = ((i % period) + period) % period;
        return m < n ? m : period - 1 - m;
    }
    return ((i % n) + n) % n;
}

} // namespace

void flag_hit_filtered(std::vector<gpu::Triangle>& triangles, const std::vector<gpu::Material>& materials)
{
    for (gpu::Triangle& t : triangles) {
        const gpu::uint material = t.material < materials.size() ? materials[t.material].flags.x : 0u;
        const bool alpha = (material & (gpu::RS_MATERIAL_ALPHA_MASK | gpu::RS_MATERIAL_ALPHA_BLEND)) != 0u;
        const bool cull = (material & gpu::RS_MATERIAL_CULL_BACK_FACES) != 0u &&
                          (t.flags & gpu::RS_PRIMITIVE_KIND_MASK) == gpu::RS_PRIMITIVE_TRIANGLE;
        t.flags &= ~(gpu::RS_TRIANGLE_HIT_FILTERED | gpu::RS_TRIANGLE_CULL_BACK_FACES);
        t.flags |= (alpha ? gpu::RS_TRIANGLE_HIT_FILTERED : 0u) | (cull ? gpu::RS_TRIANGLE_CULL_BACK_FACES : 0u);
    }
}

glm::vec4 sample_texture_level0(const PackedTextures& textures, std::uint32_t index, glm::vec4 texcoords)
{
    const gpu::TextureRecord& r = textures.records[index];
    const glm::vec3 uv1((r.image.w & gpu::RS_TEXTURE_TEXCOORD_1) != 0u ? glm::vec2(texcoords.z, texcoords.w)
                                                                        : glm::vec2(texcoords.x, texcoords.y),
                        1.0f);
    const glm::vec2 st(glm::dot(glm::vec3(r.transform_u), uv1), glm::dot(glm::vec3(r.transform_v), uv1));
    const int w = int(r.image.y), h = int(r.image.z);
    auto texel = [&](int x, int y) {
        x = wrap_texel(x, w, (r.image.w >> gpu::RS_TEXTURE_WRAP_S_SHIFT) & 3u);
        y = wrap_texel(y, h, (r.image.w >> gpu::RS_TEXTURE_WRAP_T_SHIFT) & 3u);
        const std::uint32_t v = textures.texels[r.image.x + std::uint32_t(y) * r.image.y + std::uint32_t(x)];
        return glm::vec4(float(v & 255u), float((v >> 8) & 255u), float((v >> 16) & 255u), float(v >> 24)) / 255.0f;
    };
    glm::vec2 x = glm::clamp(st * glm::vec2(float(w), float(h)), glm::vec2(-1e7f), glm::vec2(1e7f));
    if (!(x.x == x.x) || !(x.y == x.y))
        x = glm::vec2(0.0f);
    if ((r.image.w & gpu::RS_TEXTURE_NEAREST) != 0u)
        return texel(int(std::floor(x.x)), int(std::floor(x.y)));
    x -= 0.5f;
    const glm::vec2 base = glm::floor(x), f = x - base;
    const int x0 = int(base.x), y0 = int(base.y);
    return glm::mix(glm::mix(texel(x0, y0), texel(x0 + 1, y0), f.x), glm::mix(texel(x0, y0 + 1), texel(x0 + 1, y0 + 1), f.x), f.y);
}

HitFilter make_hit_filter(const std::vector<gpu::Triangle>& triangles, const std::vector<gpu::Material>& materials,
                          const std::vector<gpu::TriangleTexcoords>& texcoords, const PackedTextures& textures)
{
    (void)triangles; // the flags say which primitives ask
    return [&materials, &texcoords, &textures](const gpu::Triangle& tri, std::uint32_t primitive, glm::vec3 bary,
                                               glm::vec3 origin, glm::vec3 direction) {
        if ((tri.flags & gpu::RS_TRIANGLE_HIT_FILTERED) == 0u || tri.material >= materials.size())
            return true;
        const gpu::Material& m = materials[tri.material];
        if ((m.flags.x & (gpu::RS_MATERIAL_ALPHA_MASK | gpu::RS_MATERIAL_ALPHA_BLEND)) == 0u)
            return true;
        float alpha = m.base_color.a;
        if (m.textures.x < textures.records.size() && (tri.flags & gpu::RS_PRIMITIVE_KIND_MASK) == gpu::RS_PRIMITIVE_TRIANGLE &&
            primitive < texcoords.size()) {
            const gpu::TriangleTexcoords& tc = texcoords[primitive];
            alpha *= sample_texture_level0(textures, m.textures.x, tc.t0 * bary.x + tc.t1 * bary.y + tc.t2 * bary.z).a;
        }
        return gpu::alpha_covers(m.flags.x, m.flags.y, alpha, gpu::stochastic_alpha_hash(origin, direction, primitive));
    };
}

} // namespace rs
