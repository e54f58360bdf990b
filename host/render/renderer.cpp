#include "render/renderer.h"

#include <algorithm>
#include <cstring>
#include <vector>

#include "gpu/vk_check.h"
#include "render/bindless_textures.h"
#include "render/integrators.h"

namespace rs {

namespace {

std::string mib(std::uint64_t bytes)
{
    char text[32];
    std::snprintf(text, sizeof(text), "%.1f MiB", double(bytes) / (1024.0 * 1024.0));
    return text;
}

template <class T>
Buffer storage_buffer(const VulkanContext& context, const std::vector<T>& values, const char* what,
                      VkBufferUsageFlags usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT)
{
    std::uint64_t bytes = values.size() * sizeof(T);
    if (bytes > context.info().max_storage_buffer_range)
        throw DeviceLimitError(std::string("the scene's ") + what + " need " + mib(bytes) + ", over the device's " +
                               "maxStorageBufferRange of " + mib(context.info().max_storage_buffer_range) + " (" +
                               context.info().name + ")");
    return make_device_buffer(context, std::as_bytes(std::span(values)), usage);
}

// The per-node and per-primitive arrays: plan_storage_windows checked their sizes, and they are bound as
// windows of at most maxStorageBufferRange each (render/storage_windows.h); the nodes and triangles may be
// read as texel arrays too (scene_array_usage), as may the materials and emitters.
template <class T>
Buffer windowed_buffer(const VulkanContext& context, const std::vector<T>& values,
                       VkBufferUsageFlags usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT)
{
    return make_device_buffer(context, std::as_bytes(std::span(values)), usage);
}

std::vector<std::byte> zeros(std::size_t n) { return std::vector<std::byte>(n, std::byte{0}); }

const std::vector<std::uint32_t> no_texels; // the bindless path's texel buffer: bound, never read

std::uint64_t accumulation_bytes(const gpu::FrameParams& frame) { return std::uint64_t(frame.image.x) * frame.image.y * 16; }

} // namespace

Renderer::Renderer(const VulkanContext& context, const PackedScene& scene, const std::string& integrator,
                   const gpu::FrameParams& frame, TexturePath textures, StorageWindowCaps window_caps)
    : Renderer(context, scene, device_bvh(scene), integrator, frame, textures, window_caps)
{
}

Renderer::Renderer(const VulkanContext& context, const PackedScene& scene, const DeviceBvh& device,
                   const std::string& integrator, const gpu::FrameParams& frame, TexturePath textures,
                   StorageWindowCaps window_caps)
    : context_(context), frame_(frame), texture_path_(resolve_texture_path(textures, context, scene.textures)),
      bindless_(texture_path_ == TexturePath::bindless ? std::make_unique<BindlessTextures>(context, scene.textures)
                                                        : nullptr),
      frame_buffer_(context, sizeof(gpu::FrameParams), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                    Buffer::Memory::device),
      windows_(plan_storage_windows(context, device.nodes.size(),
                                    std::max({scene.triangles.size(), scene.shading.size(), scene.texcoords.size()}),
                                    window_caps, scene.materials.size())),
      nodes_(windowed_buffer(context, device.nodes, scene_array_usage)),
      triangles_(windowed_buffer(context, scene.triangles, scene_array_usage)),
      shading_(windowed_buffer(context, scene.shading)),
      materials_(storage_buffer(context, scene.materials, "materials", scene_array_usage)),
      lights_(storage_buffer(context, scene.lights, "lights")),
      emitters_(storage_buffer(context, scene.emitters, "emitters", scene_array_usage)),
      environment_(storage_buffer(context, scene.environment_map.table, "environment map and its sampling tables")),
      texture_records_(storage_buffer(context, bindless_ ? bindless_->records() : scene.textures.records, "texture records")),
      texels_(storage_buffer(context, bindless_ ? no_texels : scene.textures.texels, "textures (RGBA8 texels, docs/textures.md)")),
      texcoords_(windowed_buffer(context, scene.texcoords)),
      instances_(storage_buffer(context, device.instances, "instances")),
      counters_(context, sizeof(gpu::RenderCounters),
                VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                Buffer::Memory::device),
      timer_(context)
{
    if (!is_integrator(integrator))
        throw GpuError("unknown integrator '" + integrator + "'");
    max_samples_per_dispatch_ = samples_per_dispatch(integrator, scene);
    const std::vector<VkDescriptorType> bindings = scene_descriptor_types(gpu::RS_BINDING_COUNT);
    // The bindless path runs the shaders' second build (RS_BINDLESS_TEXTURES, cmake/EmbedShaders.cmake), which
    // declares the descriptor-indexing capabilities a device without them must never be given.
    pipeline_ = std::make_unique<ComputePipeline>(
        context, bindless_ ? integrator + "_bindless" : integrator, bindings, std::uint32_t(sizeof(gpu::DispatchParams)),
        specialization_with(integrator_specialization(scene), windows_),
        bindless_ ? std::max<std::uint32_t>(1u, std::uint32_t(bindless_->descriptors().size())) : 0u,
        storage_window_descriptor_counts(gpu::RS_BINDING_COUNT));
    if (bindless_)
        pipeline_->bind_sampled_images(bindless_->descriptors());
    pipeline_->bind_buffer(gpu::RS_BINDING_FRAME, frame_buffer_);
    scene_views_ = std::make_unique<SceneArrayViews>(
        bind_scene_arrays(context, *pipeline_, windows_, {nodes_, triangles_, materials_, emitters_}));
    bind_storage_windows(*pipeline_, gpu::RS_BINDING_SHADING, shading_, sizeof(gpu::TriangleShading), windows_.primitive_shift);
    pipeline_->bind_buffer(gpu::RS_BINDING_LIGHTS, lights_);
    pipeline_->bind_buffer(gpu::RS_BINDING_ENVIRONMENT, environment_);
    pipeline_->bind_buffer(gpu::RS_BINDING_TEXTURES, texture_records_);
    pipeline_->bind_buffer(gpu::RS_BINDING_TEXELS, texels_);
    bind_storage_windows(*pipeline_, gpu::RS_BINDING_TEXCOORDS, texcoords_, sizeof(gpu::TriangleTexcoords),
                         windows_.primitive_shift);
    pipeline_->bind_buffer(gpu::RS_BINDING_INSTANCES, instances_);
    allocate_accumulation(frame);
    pipeline_->bind_buffer(gpu::RS_BINDING_COUNTERS, counters_);
    upload(context_, counters_, zeros(sizeof(gpu::RenderCounters)));
    restart(frame);
}

Renderer::~Renderer() = default;

std::vector<Renderer::DeviceBuffer> Renderer::device_buffers() const
{
    std::vector<DeviceBuffer> buffers{{"frame", frame_buffer_.size()},         {"nodes", nodes_.size()},
            {"triangles", triangles_.size()},        {"shading", shading_.size()},
            {"texcoords", texcoords_.size()},        {"instances", instances_.size()},
            {"materials", materials_.size()},        {"lights", lights_.size()},
            {"emitters", emitters_.size()},          {"environment", environment_.size()},
            {"texture records", texture_records_.size()}, {"texels", texels_.size()},
            {"accumulation", accumulation_ ? accumulation_->size() : 0}, {"counters", counters_.size()}};
    if (bindless_)
        buffers.push_back({"texture images", bindless_->image_bytes()});
    return buffers;
}

void Renderer::restart(const gpu::FrameParams& frame)
{
    // The previous batch's shader accesses must be complete before the host overwrites these buffers.
    vk_check(vkQueueWaitIdle(context_.queue()), "vkQueueWaitIdle");
    if (accumulation_bytes(frame) > accumulation_->size())
        allocate_accumulation(frame);
    frame_ = frame;
    pass_.reset();
    upload(context_, frame_buffer_, std::as_bytes(std::span(&frame_, 1)));
    context_.submit_and_wait([&](VkCommandBuffer cmd) {
        VkMemoryBarrier before{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
        before.srcAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;
        before.dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &before, 0,
                             nullptr, 0, nullptr);
        vkCmdFillBuffer(cmd, accumulation_->handle(), 0, VK_WHOLE_SIZE, 0);
        VkMemoryBarrier after{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
        after.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        after.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &after, 0,
                             nullptr, 0, nullptr);
    });
    samples_done_ = 0;
}

void Renderer::add_samples(std::uint32_t samples, const std::function<void(std::uint32_t)>& progress)
{
    const std::uint32_t width = frame_.image.x;
    const std::uint32_t height = frame_.image.y;
    const std::uint32_t tile_w = std::min(width, tile_size);
    const std::uint32_t tile_h = std::min(height, tile_size);
    const std::uint32_t batch = std::clamp<std::uint32_t>(samples_per_submission / (tile_w * tile_h), 1u, 1u << 16);
    // A progressive pass in progress is finished first, so that every pixel starts from the same count.
    while (pass_ && !add_samples_until(0, std::chrono::steady_clock::time_point::min())) {
    }
    std::uint32_t target = samples_done_ + samples;
    while (samples_done_ < target) {
        std::uint32_t n = std::min(batch, target - samples_done_);
        for (std::uint32_t y0 = 0; y0 < height; y0 += tile_h) {
            for (std::uint32_t x0 = 0; x0 < width; x0 += tile_w) {
                gpu::DispatchParams params{};
                params.tile = glm::uvec4(x0, y0, std::min(tile_w, width - x0), std::min(tile_h, height - y0));
                params.samples = glm::uvec4(samples_done_, n, 0u, 0u);
                dispatch(params);
            }
        }
        samples_done_ += n;
        if (progress)
            progress(samples_done_);
    }
}

bool Renderer::add_samples_until(std::uint32_t samples, std::chrono::steady_clock::time_point deadline,
                                 std::uint32_t tile)
{
    if (!pass_) {
        if (samples == 0)
            return true;
        pass_ = Pass{samples_done_ + samples, samples_done_, 0, std::clamp(tile, 1u, tile_size)};
    }
    const std::uint32_t width = frame_.image.x;
    const std::uint32_t height = frame_.image.y;
    const std::uint32_t tile_w = std::min(width, pass_->tile);
    const std::uint32_t tile_h = std::min(height, pass_->tile);
    const std::uint32_t tiles_x = (width + tile_w - 1) / tile_w;
    const std::uint32_t tiles = tiles_x * ((height + tile_h - 1) / tile_h);
    const std::uint32_t batch = std::clamp<std::uint32_t>(samples_per_submission / (tile_w * tile_h), 1u, 1u << 16);
    for (;;) {
        std::uint32_t n = std::min(batch, pass_->target - pass_->batch_first);
        std::uint32_t x0 = pass_->next_tile % tiles_x * tile_w;
        std::uint32_t y0 = pass_->next_tile / tiles_x * tile_h;
        gpu::DispatchParams params{};
        params.tile = glm::uvec4(x0, y0, std::min(tile_w, width - x0), std::min(tile_h, height - y0));
        params.samples = glm::uvec4(pass_->batch_first, n, 0u, 0u);
        dispatch(params);
        if (++pass_->next_tile == tiles) {
            pass_->next_tile = 0;
            pass_->batch_first += n;
            if (pass_->batch_first == pass_->target) {
                samples_done_ = pass_->target;
                pass_.reset();
                return true;
            }
        }
        if (std::chrono::steady_clock::now() >= deadline)
            return false;
    }
}

void Renderer::dispatch(const gpu::DispatchParams& params)
{
    context_.submit_and_wait([&](VkCommandBuffer cmd) {
        // Each submission reads and adds to what the previous one wrote.
        VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
        barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
        barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &barrier,
                             0, nullptr, 0, nullptr);
        timer_.record_start(cmd);
        // The samples in dispatches of at most max_samples_per_dispatch_ (IntegratorInfo), one submission.
        const std::uint32_t end = params.samples.x + params.samples.y;
        for (std::uint32_t first = params.samples.x; first < end; first += max_samples_per_dispatch_) {
            if (first != params.samples.x)
                vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1,
                                     &barrier, 0, nullptr, 0, nullptr);
            gpu::DispatchParams part = params;
            part.samples.x = first;
            part.samples.y = std::min(max_samples_per_dispatch_, end - first);
            pipeline_->record_bind(cmd, &part);
            vkCmdDispatch(cmd, (params.tile.z + gpu::RS_WORKGROUP_SIZE_X - 1) / gpu::RS_WORKGROUP_SIZE_X,
                          (params.tile.w + gpu::RS_WORKGROUP_SIZE_Y - 1) / gpu::RS_WORKGROUP_SIZE_Y, 1);
        }
        timer_.record_stop(cmd);
    });
    gpu_seconds_ += timer_.seconds();
}

void Renderer::allocate_accumulation(const gpu::FrameParams& frame)
{
    if (accumulation_bytes(frame) > context_.info().max_storage_buffer_range)
        throw DeviceLimitError("a " + std::to_string(frame.image.x) + "x" + std::to_string(frame.image.y) +
                               " image needs " + mib(accumulation_bytes(frame)) + " of accumulation, over the device's " +
                               "maxStorageBufferRange of " + mib(context_.info().max_storage_buffer_range));
    accumulation_.reset();
    accumulation_.emplace(context_, accumulation_bytes(frame),
                          VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                          Buffer::Memory::device);
    pipeline_->bind_buffer(gpu::RS_BINDING_ACCUMULATION, *accumulation_);
}

Image Renderer::mean() const
{
    std::vector<glm::vec4> sums(std::size_t(frame_.image.x) * frame_.image.y);
    download(context_, *accumulation_, std::as_writable_bytes(std::span(sums)));
    Image image(frame_.image.x, frame_.image.y);
    for (std::size_t i = 0; i < sums.size(); ++i)
        image.pixels[i] = sums[i].w > 0.0f ? glm::vec3(sums[i]) / sums[i].w : glm::vec3(0.0f);
    return image;
}

RenderCounts Renderer::counts() const
{
    gpu::RenderCounters c{};
    download(context_, counters_, std::as_writable_bytes(std::span(&c, 1)));
    RenderCounts r;
    r.rays = (std::uint64_t(c.rays.y) << 32) | c.rays.x;
    r.nonfinite_samples = c.nonfinite.x;
    r.truncated_invocations = c.nonfinite.y;
    r.dropped_rays = (std::uint64_t(c.dropped.y) << 32) | c.dropped.x;
    return r;
}

} // namespace rs
