// Renders a packed scene on the GPU: uploads it, dispatches an integrator over the image in bounded tiles
// and sample batches, accumulates the samples per pixel, and reads the mean back.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gpu/buffer.h"
#include "gpu/compute_pipeline.h"
#include "gpu/vulkan_context.h"
#include "image/image.h"
#include "packed/device_bvh.h"
#include "packed/packed_scene.h"
#include "render/storage_windows.h"
#include "render/texture_path.h"

namespace rs {

// A scene that does not fit the device (a buffer over maxStorageBufferRange, say).
struct DeviceLimitError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct RenderCounts {
    std::uint64_t rays = 0;
    std::uint32_t nonfinite_samples = 0;
    std::uint32_t truncated_invocations = 0; // sample loops the driver cut short (RenderCounters::nonfinite.y)
    std::uint64_t dropped_rays = 0; // whitted: ray-tree branches dropped from a full ray stack
};

class BindlessTextures;

class Renderer {
public:
    // `textures` chooses how the shaders read textures (render/texture_path.h, docs/textures.md).
    // window_caps cap the storage windows of nodes and primitives below the device's
    // maxStorageBufferRange (render/storage_windows.h), so that tests see a small scene span several.
    Renderer(const VulkanContext& context, const PackedScene& scene, const std::string& integrator,
             const gpu::FrameParams& frame, TexturePath textures = TexturePath::automatic,
             StorageWindowCaps window_caps = {});
    ~Renderer();

    // Clears the accumulation and takes new frame constants: camera, settings, and image size (a larger
    // image than any before reallocates the accumulation buffer).
    void restart(const gpu::FrameParams& frame);
    // Adds `samples` samples per pixel; `progress` is told the samples per pixel done after each batch.
    void add_samples(std::uint32_t samples, const std::function<void(std::uint32_t)>& progress = {});
    // Progressive rendering (the viewer): works on a pass of `samples` samples per pixel tile by tile and
    // returns after the first tile that ends at or past `deadline`; the next call resumes the pass where
    // this one stopped. Returns true when the pass completed. Until then some tiles hold one pass more than
    // others, which the per-pixel mean allows for (each pixel's sum carries its own sample count).
    // `tile` (pixels a side, at most tile_size) sets the granularity of a new pass: smaller tiles keep
    // frames short on a slow device; a pass in progress keeps the size it started with.
    bool add_samples_until(std::uint32_t samples, std::chrono::steady_clock::time_point deadline,
                           std::uint32_t tile = tile_size);
    bool pass_in_progress() const { return pass_.has_value(); }
    std::uint32_t samples_done() const { return samples_done_; } // complete passes only
    const gpu::FrameParams& frame() const { return frame_; }
    // vec4 per pixel (rgb radiance sum, w sample count), for passes that read it on the device; valid until
    // the next restart. Writes to it are complete when add_samples* return.
    const Buffer& accumulation() const { return *accumulation_; }
    double gpu_seconds() const { return gpu_seconds_; }
    TexturePath texture_path() const { return texture_path_; } // buffers or bindless, as resolved
    const StorageWindows& storage_windows() const { return windows_; } // how the nodes and primitives are bound
    const BindlessTextures* bindless_textures() const { return bindless_.get(); } // null on the buffer path

    Image mean() const; // the accumulated mean radiance per pixel
    RenderCounts counts() const;
    // Every device buffer this renderer holds, by name, with its size in bytes (`raystack render --stats`).
    struct DeviceBuffer {
        const char* name;
        std::uint64_t bytes;
    };
    std::vector<DeviceBuffer> device_buffers() const;
    // The 4-wide BVH nodes uploaded (packed/device_bvh.h), so that `--stats` need not collapse the tree again.
    std::size_t wide_node_count() const { return std::size_t(nodes_.size() / sizeof(gpu::WideBvhNode)); }

    // Pixel-samples one submission may hold, so that no submission runs long enough for a GPU watchdog.
    static constexpr std::uint32_t samples_per_submission = 1u << 18;
    static constexpr std::uint32_t tile_size = 256;

private:
    // The public constructor's work, given the scene's BVH in the GPU's layout (packed/device_bvh.h).
    Renderer(const VulkanContext& context, const PackedScene& scene, const DeviceBvh& device, const std::string& integrator,
             const gpu::FrameParams& frame, TexturePath textures, StorageWindowCaps window_caps);

    const VulkanContext& context_;
    gpu::FrameParams frame_;
    TexturePath texture_path_;
    std::unique_ptr<BindlessTextures> bindless_; // images and samplers of the bindless path
    Buffer frame_buffer_;
    StorageWindows windows_; // how nodes_, triangles_, shading_ and texcoords_ are bound
    Buffer nodes_;
    Buffer triangles_;
    Buffer shading_;
    Buffer materials_;
    Buffer lights_;
    Buffer emitters_;
    Buffer environment_;
    Buffer texture_records_; // shared/texture_layout.h
    Buffer texels_;
    Buffer texcoords_;
    Buffer instances_;       // the two-level BVH's placements (docs/instancing.md)
    std::uint32_t max_samples_per_dispatch_ = 1u << 16; // samples_per_dispatch() (integrators.h)
    std::optional<Buffer> accumulation_; // reallocated by restart for a larger image
    Buffer counters_;
    std::unique_ptr<SceneArrayViews> scene_views_; // the texel arrays' views (render/storage_windows.h)
    std::unique_ptr<ComputePipeline> pipeline_;
    GpuTimer timer_;
    std::uint32_t samples_done_ = 0;
    double gpu_seconds_ = 0.0;

    // A pass of add_samples_until in progress: samples [first, target) per pixel, batch by batch; the
    // current batch has reached tile `next_tile` in row-major tile order.
    struct Pass {
        std::uint32_t target = 0;
        std::uint32_t batch_first = 0;
        std::uint32_t next_tile = 0;
        std::uint32_t tile = tile_size;
    };
    std::optional<Pass> pass_;
    void allocate_accumulation(const gpu::FrameParams& frame);
    void dispatch(const gpu::DispatchParams& params);
};

} // namespace rs
