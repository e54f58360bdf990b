// The viewer's display pass: the accumulation buffer's mean, tone-mapped on the device into 8-bit pixels
// of the window's size (shaders/display.comp), then copied into a swapchain image. No readback: the image
// stays on the device from the integrator to the screen.
#pragma once

#include <memory>
#include <optional>

#include <glm/glm.hpp>
#include <vulkan/vulkan.h>

#include "gpu/buffer.h"
#include "gpu/compute_pipeline.h"
#include "gpu/vulkan_context.h"
#include "image/tonemap.h"

namespace rs {

class DisplayPass {
public:
    explicit DisplayPass(const VulkanContext& context);

    // Host side, before recording and while no submitted work uses the pass: points the pass at
    // `accumulation` and sizes its pixel buffer for a `target`-sized window.
    void prepare(const Buffer& accumulation, glm::uvec2 target);

    // Records the encode: a `source`-sized accumulation (vec4 sums) into target-sized 8-bit pixels, after
    // the integrator's compute writes and any earlier frame's copy out of the pixel buffer.
    void record_encode(VkCommandBuffer cmd, glm::uvec2 source, const ToneMapping& mapping, bool bgra) const;
    // Records the copy of the pixels into `image`, which must be in TRANSFER_DST_OPTIMAL layout and of the
    // target size.
    void record_copy(VkCommandBuffer cmd, VkImage image) const;

    const Buffer& pixels() const { return *pixels_; } // uint per pixel, byte 0 first, rows top to bottom
    glm::uvec2 target() const { return target_; }

private:
    const VulkanContext& context_;
    ComputePipeline pipeline_;
    std::optional<Buffer> pixels_;
    VkBuffer bound_accumulation_ = VK_NULL_HANDLE;
    glm::uvec2 target_{0, 0};
};

} // namespace rs
