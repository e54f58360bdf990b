// The glTF -> classic-coefficient mapping (shaders/shared/classic_terms.h) is one definition compiled twice:
// by the host (host/scene/material.cpp) and by the shaders (lib/textures.glsl, after texturing). A tiny
// compute kernel (shaders/classic_terms_check.comp) evaluates it on the device for parameter sets that reach
// every branch and clamp; the host's to_gpu_material must give the same numbers.
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "gpu/buffer.h"
#include "gpu/compute_pipeline.h"
#include "gpu/vulkan_context.h"
#include "scene/material.h"

namespace rs {
namespace {

std::vector<Material> parameter_sets()
{
    std::vector<Material> out;
    const float roughness[] = {0.0f, 0.1f, 0.3f, 0.6f, 0.8f, 1.0f};
    for (int i = 0; i < 48; ++i) {
        Material m;
        float f = float(i) / 47.0f;
        m.base_color = glm::vec3(f, 1.0f - f, 0.5f + 0.6f * std::sin(7.0f * f)); // the last channel leaves [0, 1]
        m.metallic = i % 3 == 0 ? 0.0f : (i % 3 == 1 ? 1.0f : 0.4f);
        m.roughness = roughness[i % 6];
        m.specular = i % 4 == 0 ? 0.0f : 0.25f * float(i % 5);
        m.specular_color = glm::vec3(1.0f, 0.5f + f, 2.0f * f);
        m.transmission = i % 5 == 0 ? 0.7f : 0.0f;
        m.ior = i % 7 == 0 ? 1.0f : 1.3f + 0.05f * float(i % 9);
        out.push_back(m);
    }
    return out;
}

TEST(ClassicTermsGpu, ShaderAndHostMapMaterialsAlike)
{
    VulkanContext context{ContextOptions{true, std::nullopt}};
    const std::vector<Material> sets = parameter_sets();
    std::vector<glm::vec4> inputs;
    for (const Material& m : sets) {
        inputs.push_back(glm::vec4(m.base_color, m.metallic));
        inputs.push_back(glm::vec4(m.roughness, m.specular, m.transmission, m.ior));
        inputs.push_back(glm::vec4(m.specular_color, 0.0f));
    }
    Buffer in = make_device_buffer(context, std::as_bytes(std::span(inputs)), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    Buffer out(context, sets.size() * 5 * sizeof(glm::vec4), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
               Buffer::Memory::device);
    {
        ComputePipeline pipeline(context, "classic_terms_check",
                                 {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER}, sizeof(glm::uvec4));
        pipeline.bind_buffer(0, in);
        pipeline.bind_buffer(1, out);
        const glm::uvec4 count(std::uint32_t(sets.size()), 0u, 0u, 0u);
        context.submit_and_wait([&](VkCommandBuffer cmd) {
            pipeline.record_bind(cmd, &count);
            vkCmdDispatch(cmd, (count.x + 63u) / 64u, 1, 1);
        });
    }
    std::vector<glm::vec4> device(sets.size() * 5);
    download(context, out, std::as_writable_bytes(std::span(device)));

    // Equal up to rounding (the device may contract a * b + c into one fused operation).
    auto same = [](glm::vec4 a, glm::vec4 b) {
        for (int k = 0; k < 3; ++k)
            if (!(std::abs(a[k] - b[k]) <= 1e-5f * std::max(1.0f, std::abs(b[k]))))
                return false;
        return true;
    };
    std::size_t mirrors = 0, glossy = 0, fresnel = 0;
    for (std::size_t i = 0; i < sets.size(); ++i) {
        const gpu::Material h = to_gpu_material(sets[i]);
        const glm::vec4* d = &device[5 * i];
        EXPECT_TRUE(same(d[0], h.ambient)) << "ka, set " << i;
        EXPECT_NEAR(d[0].w, h.diffuse.w, 1e-5f * h.diffuse.w) << "q, set " << i;
        EXPECT_TRUE(same(d[1], h.diffuse)) << "kd, set " << i;
        EXPECT_NEAR(d[1].w, h.reflection.w, 1e-5f * h.reflection.w) << "glossy lobe, set " << i;
        EXPECT_TRUE(same(d[2], h.specular)) << "ks, set " << i;
        EXPECT_EQ(d[2].w > 0.0f, (h.flags.x & gpu::RS_MATERIAL_FRESNEL) != 0u) << "Fresnel mode, set " << i;
        EXPECT_TRUE(same(d[3], h.reflection)) << "k_refl, set " << i;
        EXPECT_TRUE(same(d[4], h.transmission)) << "k_trans, set " << i;
        mirrors += h.reflection.w == 0.0f;
        glossy += h.reflection.w > 0.0f;
        fresnel += d[2].w > 0.0f;
    }
    EXPECT_GT(mirrors, 0u);
    EXPECT_GT(glossy, 0u);
    EXPECT_GT(fresnel, 0u);
    EXPECT_LT(fresnel, sets.size());
    EXPECT_EQ(context.validation_messages(), 0u);
}

} // namespace
} // namespace rs
