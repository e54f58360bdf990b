// raystack info: the Vulkan devices, the one raystack would choose, and the limits and features it uses.
#include <iostream>

#include "app/commands.h"
#include "gpu/vk_check.h"
#include "gpu/vulkan_context.h"

namespace rs::app {

namespace {
struct InfoOptions {
    bool validate = false;
    std::optional<std::uint32_t> device;
};

const char* yes_no(bool b) { return b ? "yes" : "no"; }
} // namespace

Command add_info_command(CLI::App& app)
{
    auto options = std::make_shared<InfoOptions>();
    CLI::App* sub = app.add_subcommand("info", "List the Vulkan devices and the limits and features raystack relies on");
    sub->add_option("--device", options->device, "Index of the device to choose (default: discrete, integrated, virtual, CPU)");
    sub->add_flag("--validate", options->validate, "Enable the Vulkan validation layers");
    return {sub, [options]() {
        try {
            VulkanContext context({options->validate, options->device});
            for (const DeviceInfo& d : context.devices()) {
                bool chosen = d.index == context.info().index;
                std::cout << (chosen ? "* " : "  ") << "device " << d.index << ": " << d.name << " ("
                          << device_type_name(d.type) << ")" << (chosen ? "  [chosen]" : "") << "\n"
                          << "    driver: " << d.driver_name << " " << d.driver_info << "\n"
                          << "    Vulkan " << VK_API_VERSION_MAJOR(d.api_version) << "." << VK_API_VERSION_MINOR(d.api_version)
                          << "." << VK_API_VERSION_PATCH(d.api_version) << "\n"
                          << "    maxStorageBufferRange: " << d.max_storage_buffer_range << " bytes\n"
                          << "    maxComputeWorkGroupInvocations: " << d.max_compute_workgroup_invocations << "\n"
                          << "    maxPushConstantsSize: " << d.max_push_constants_size << " bytes\n"
                          << "    storage buffers per shader: " << d.max_storage_buffers << "\n"
                          << "    subgroup size: " << d.subgroup_size << "\n"
                          << "    device-local memory: " << (d.device_local_bytes >> 20) << " MiB\n"
                          << "    compute queue: " << yes_no(d.has_compute_queue)
                          << ", timestamps: " << yes_no(d.timestamps) << " (period " << d.timestamp_period_ns << " ns)\n"
                          << "    descriptor indexing: " << yes_no(d.descriptor_indexing)
                          << ", bindless textures: " << yes_no(d.bindless_textures)
                          << (d.bindless_textures ? " (--textures auto uses them; max " + std::to_string(d.max_sampled_images) +
                                                        " sampled images)"
                                                  : " (--textures auto reads textures from buffers)")
                          << ", ray query: " << yes_no(d.ray_query)
                          << " (with acceleration structures: the bench's gpu-rq tracer)\n"
                          << "    host memory import: " << yes_no(d.host_pointer_alignment > 0)
                          << (d.host_pointer_alignment > 0 && d.type == VK_PHYSICAL_DEVICE_TYPE_CPU
                                  ? " (a CPU device: buffers of 2 MiB or more in raystack's huge-page memory)"
                                  : "")
                          << "\n";
            }
            return 0;
        } catch (const std::exception& e) {
            std::cerr << "raystack: error: " << e.what() << "\n";
            return 1;
        }
    }};
}

} // namespace rs::app
