// Renders a packed scene on the GPU: uploads it, dispatches an integrator over the image in bounded tiles
// and sample batches, accumulates the samples per pixel, and reads the mean back.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "gpu/buffer.h"
#include "gpu/compute_pipeline.h"
#include "gpu/vulkan_context.h"
#include "image/image.h"
#include "packed/packed_scene.h"

namespace rs {

// A scene that does not fit the device (a buffer over maxStorageBufferRange, say).
struct DeviceLimitError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct RenderCounts {
    std::uint64_t rays = 0;
    std::uint32_t nonfinite_samples = 0;
};

class Renderer {
public:
    Renderer(const VulkanContext& context, const PackedScene& scene, const std::string& integrator,
             const gpu::FrameParams& frame);

    // Clears the accumulation and takes new frame constants (camera, image size stays).
    void restart(const gpu::FrameParams& frame);
    // Adds `samples` samples per pixel; `progress` is told the samples per pixel done after each batch.
    void add_samples(std::uint32_t samples, const std::function<void(std::uint32_t)>& progress = {});
    std::uint32_t samples_done() const { return samples_done_; }
    double gpu_seconds() const { return gpu_seconds_; }

    Image mean() const; // the accumulated mean radiance per pixel
    RenderCounts counts() const;

    // Pixel-samples one submission may hold, so that no submission runs long enough for a GPU watchdog.
    static constexpr std::uint32_t samples_per_submission = 1u << 18;
    static constexpr std::uint32_t tile_size = 256;

private:
    const VulkanContext& context_;
    gpu::FrameParams frame_;
    Buffer frame_buffer_;
    Buffer nodes_;
    Buffer triangles_;
    Buffer shading_;
    Buffer materials_;
    Buffer lights_;
    Buffer emitters_;
    Buffer accumulation_;
    Buffer counters_;
    std::unique_ptr<ComputePipeline> pipeline_;
    GpuTimer timer_;
    std::uint32_t samples_done_ = 0;
    double gpu_seconds_ = 0.0;
};

} // namespace rs
