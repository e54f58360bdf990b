#include "gpu/vulkan_context.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <iostream>

#include "gpu/host_allocation.h"
#include "gpu/vk_check.h"

namespace rs {

namespace {

constexpr const char* validation_layer = "VK_LAYER_KHRONOS_validation";

bool env_flag(const char* name)
{
    const char* v = std::getenv(name);
    return v && *v && std::strcmp(v, "0") != 0;
}

bool has_layer(const char* name)
{
    std::uint32_t n = 0;
    vkEnumerateInstanceLayerProperties(&n, nullptr);
    std::vector<VkLayerProperties> layers(n);
    vkEnumerateInstanceLayerProperties(&n, layers.data());
    return std::any_of(layers.begin(), layers.end(), [&](const VkLayerProperties& l) { return std::strcmp(l.layerName, name) == 0; });
}

bool has_device_extension(VkPhysicalDevice pd, const char* name)
{
    std::uint32_t n = 0;
    vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, nullptr);
    std::vector<VkExtensionProperties> exts(n);
    vkEnumerateDeviceExtensionProperties(pd, nullptr, &n, exts.data());
    return std::any_of(exts.begin(), exts.end(), [&](const VkExtensionProperties& e) { return std::strcmp(e.extensionName, name) == 0; });
}

std::optional<std::uint32_t> compute_queue_family(VkPhysicalDevice pd, VkSurfaceKHR surface = VK_NULL_HANDLE)
{
    std::uint32_t n = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, nullptr);
    std::vector<VkQueueFamilyProperties> families(n);
    vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, families.data());
    auto presents = [&](std::uint32_t i) {
        VkBool32 supported = VK_FALSE;
        return surface == VK_NULL_HANDLE ||
               (vkGetPhysicalDeviceSurfaceSupportKHR(pd, i, surface, &supported) == VK_SUCCESS && supported);
    };
    // Prefer a family with compute and graphics (the viewer presents from the same queue), then any compute.
    // With a surface only the first will do: the viewer's overlay draws with a graphics pipeline.
    for (std::uint32_t i = 0; i < n; ++i)
        if ((families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) && (families[i].queueFlags & VK_QUEUE_GRAPHICS_BIT) &&
            presents(i))
            return i;
    if (surface != VK_NULL_HANDLE)
        return std::nullopt;
    for (std::uint32_t i = 0; i < n; ++i)
        if (families[i].queueFlags & VK_QUEUE_COMPUTE_BIT)
            return i;
    return std::nullopt;
}

DeviceInfo describe(VkPhysicalDevice pd, std::uint32_t index, VkSurfaceKHR surface)
{
    VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
    VkPhysicalDeviceSubgroupProperties subgroup{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES, &driver};
    VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &subgroup};
    vkGetPhysicalDeviceProperties2(pd, &props);
    VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
    VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &f12};
    vkGetPhysicalDeviceFeatures2(pd, &features);

    DeviceInfo d;
    d.index = index;
    d.name = props.properties.deviceName;
    d.type = props.properties.deviceType;
    d.driver_name = driver.driverName;
    d.driver_info = driver.driverInfo;
    d.api_version = props.properties.apiVersion;
    d.max_storage_buffer_range = props.properties.limits.maxStorageBufferRange;
    d.max_compute_workgroup_invocations = props.properties.limits.maxComputeWorkGroupInvocations;
    d.max_push_constants_size = props.properties.limits.maxPushConstantsSize;
    d.subgroup_size = subgroup.subgroupSize;
    d.timestamp_period_ns = props.properties.limits.timestampPeriod;
    d.descriptor_indexing = f12.runtimeDescriptorArray && f12.shaderStorageBufferArrayNonUniformIndexing;
    d.bindless_textures = f12.runtimeDescriptorArray && f12.shaderSampledImageArrayNonUniformIndexing &&
                          f12.descriptorBindingPartiallyBound;
    const VkPhysicalDeviceLimits& limits = props.properties.limits;
    d.max_sampled_images = std::min({limits.maxPerStageDescriptorSampledImages, limits.maxDescriptorSetSampledImages,
                                     limits.maxPerStageResources});
    d.max_image_dimension_2d = limits.maxImageDimension2D;
    d.max_storage_buffers = std::min({limits.maxPerStageDescriptorStorageBuffers, limits.maxDescriptorSetStorageBuffers,
                                      limits.maxPerStageResources});
    // The extension structures are chained only where the device has the extensions.
    if (has_device_extension(pd, VK_KHR_RAY_QUERY_EXTENSION_NAME) &&
        has_device_extension(pd, VK_KHR_ACCELERATION_STRUCTURE_EXTENSION_NAME) &&
        has_device_extension(pd, VK_KHR_DEFERRED_HOST_OPERATIONS_EXTENSION_NAME)) {
        VkPhysicalDeviceRayQueryFeaturesKHR rq{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_QUERY_FEATURES_KHR};
        VkPhysicalDeviceAccelerationStructureFeaturesKHR as{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ACCELERATION_STRUCTURE_FEATURES_KHR, &rq};
        VkPhysicalDeviceFeatures2 rq_features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &as};
        vkGetPhysicalDeviceFeatures2(pd, &rq_features);
        d.ray_query = rq.rayQuery && as.accelerationStructure && f12.bufferDeviceAddress;
        VkPhysicalDeviceAccelerationStructurePropertiesKHR as_props{
            VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ACCELERATION_STRUCTURE_PROPERTIES_KHR};
        VkPhysicalDeviceProperties2 rq_props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &as_props};
        vkGetPhysicalDeviceProperties2(pd, &rq_props);
        if (d.ray_query)
            d.acceleration_structure_scratch_alignment = as_props.minAccelerationStructureScratchOffsetAlignment;
    }

    if (has_device_extension(pd, VK_EXT_EXTERNAL_MEMORY_HOST_EXTENSION_NAME)) {
        VkPhysicalDeviceExternalMemoryHostPropertiesEXT host{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_EXTERNAL_MEMORY_HOST_PROPERTIES_EXT};
        VkPhysicalDeviceProperties2 host_props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &host};
        vkGetPhysicalDeviceProperties2(pd, &host_props);
        d.host_pointer_alignment = host.minImportedHostPointerAlignment;
    }

    std::optional<std::uint32_t> family = compute_queue_family(pd);
    d.has_compute_queue = family.has_value();
    if (surface != VK_NULL_HANDLE) {
        family = compute_queue_family(pd, surface);
        d.presents = family.has_value() && has_device_extension(pd, VK_KHR_SWAPCHAIN_EXTENSION_NAME);
    }
    if (family) {
        std::uint32_t n = 0;
        vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, nullptr);
        std::vector<VkQueueFamilyProperties> families(n);
        vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, families.data());
        d.timestamps = families[*family].timestampValidBits > 0 && d.timestamp_period_ns > 0.0f;
    }
    VkPhysicalDeviceMemoryProperties mem;
    vkGetPhysicalDeviceMemoryProperties(pd, &mem);
    for (std::uint32_t i = 0; i < mem.memoryHeapCount; ++i)
        if (mem.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
            d.device_local_bytes += mem.memoryHeaps[i].size;
    return d;
}

int type_rank(VkPhysicalDeviceType type)
{
    switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 3;
    default: return 4;
    }
}

bool usable(const DeviceInfo& d, bool present)
{
    return d.has_compute_queue && d.api_version >= VK_API_VERSION_1_2 && (!present || d.presents);
}

} // namespace

const char* device_type_name(VkPhysicalDeviceType type)
{
    switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete GPU";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated GPU";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual GPU";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "CPU";
    default: return "other";
    }
}

VKAPI_ATTR VkBool32 VKAPI_CALL VulkanContext::on_validation_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                                    VkDebugUtilsMessageTypeFlagsEXT,
                                                                    const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                                    void* self)
{
    if (severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
        static_cast<VulkanContext*>(self)->validation_messages_++;
        std::cerr << "raystack: vulkan validation: " << (data->pMessage ? data->pMessage : "(no message)") << "\n";
    }
    return VK_FALSE;
}

VulkanContext::VulkanContext(const ContextOptions& options)
{
    bool validate = options.validate || env_flag("RAYSTACK_VALIDATE");
    if (validate && !has_layer(validation_layer))
        throw GpuError("validation requested but the layer VK_LAYER_KHRONOS_validation is not installed "
                       "(Debian: vulkan-validationlayers)");

    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "raystack";
    app.apiVersion = VK_API_VERSION_1_2;

    std::vector<const char*> layers;
    std::vector<const char*> extensions;
    VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
    VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
    features.enabledValidationFeatureCount = 1;
    features.pEnabledValidationFeatures = enables;
    VkDebugUtilsMessengerCreateInfoEXT messenger_info{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    messenger_info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    messenger_info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                 VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    messenger_info.pfnUserCallback = on_validation_message;
    messenger_info.pUserData = this;

    VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    info.pApplicationInfo = &app;
    if (validate) {
        layers.push_back(validation_layer);
        extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
        // The messenger chained here also reports what happens inside vkCreateInstance itself.
        messenger_info.pNext = &features;
        info.pNext = &messenger_info;
    }
    info.enabledLayerCount = static_cast<std::uint32_t>(layers.size());
    info.ppEnabledLayerNames = layers.data();
    for (const std::string& name : options.surface_extensions)
        extensions.push_back(name.c_str());
    info.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
    info.ppEnabledExtensionNames = extensions.data();
    VkResult r = vkCreateInstance(&info, nullptr, &instance_);
    if (r == VK_ERROR_INCOMPATIBLE_DRIVER)
        throw GpuError("no Vulkan driver found (install mesa-vulkan-drivers for the CPU driver lavapipe)");
    vk_check(r, "vkCreateInstance");

    try {
        if (validate) {
            messenger_info.pNext = nullptr;
            auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
                vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
            if (!create)
                throw GpuError("vkCreateDebugUtilsMessengerEXT is not available");
            vk_check(create(instance_, &messenger_info, nullptr, &messenger_), "vkCreateDebugUtilsMessengerEXT");
        }
        if (options.create_surface) {
            surface_ = options.create_surface(instance_);
            if (surface_ == VK_NULL_HANDLE)
                throw GpuError("could not create a Vulkan surface for the window");
        }
        const bool present = surface_ != VK_NULL_HANDLE;
        const char* needs = present ? " lacks Vulkan 1.2 or a queue that computes and presents to the window"
                                    : " lacks Vulkan 1.2 or a compute queue";

        std::uint32_t n = 0;
        vk_check(vkEnumeratePhysicalDevices(instance_, &n, nullptr), "vkEnumeratePhysicalDevices");
        std::vector<VkPhysicalDevice> physical(n);
        vk_check(vkEnumeratePhysicalDevices(instance_, &n, physical.data()), "vkEnumeratePhysicalDevices");
        if (n == 0)
            throw GpuError("no Vulkan device found (install mesa-vulkan-drivers for the CPU driver lavapipe)");
        for (std::uint32_t i = 0; i < n; ++i)
            devices_.push_back(describe(physical[i], i, surface_));

        if (options.device_index) {
            if (*options.device_index >= n)
                throw GpuError("--device " + std::to_string(*options.device_index) + ": only " + std::to_string(n) +
                               " Vulkan device(s) (see raystack info)");
            chosen_ = *options.device_index;
            if (!usable(devices_[chosen_], present))
                throw GpuError("--device " + std::to_string(chosen_) + ": " + devices_[chosen_].name + needs);
        } else {
            // Discrete, then integrated, then virtual, then CPU; enumeration order breaks ties.
            std::optional<std::size_t> best;
            for (std::size_t i = 0; i < devices_.size(); ++i)
                if (usable(devices_[i], present) &&
                    (!best || type_rank(devices_[i].type) < type_rank(devices_[*best].type)))
                    best = i;
            if (!best)
                throw GpuError(present ? "no Vulkan 1.2 device with a queue that computes and presents to the window"
                                       : "no Vulkan 1.2 device with a compute queue found");
            chosen_ = *best;
        }
        physical_device_ = physical[chosen_];
        queue_family_ = *compute_queue_family(physical_device_, surface_);

        float priority = 1.0f;
        VkDeviceQueueCreateInfo queue_info{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
        queue_info.queueFamilyIndex = queue_family_;
        queue_info.queueCount = 1;
        queue_info.pQueuePriorities = &priority;
        VkDeviceCreateInfo device_info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
        device_info.queueCreateInfoCount = 1;
        device_info.pQueueCreateInfos = &queue_info;
        std::vector<const char*> device_extensions;
        if (present)
            device_extensions.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
        // Ray queries (VK_KHR_ray_query): acceleration structures are built from buffer device addresses, and
        // VK_KHR_acceleration_structure requires VK_KHR_deferred_host_operations (its extension dependencies).
        VkPhysicalDeviceVulkan12Features enable12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
        VkPhysicalDeviceAccelerationStructureFeaturesKHR enable_as{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ACCELERATION_STRUCTURE_FEATURES_KHR};
        VkPhysicalDeviceRayQueryFeaturesKHR enable_rq{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_QUERY_FEATURES_KHR};
        ray_query_enabled_ = options.ray_query && devices_[chosen_].ray_query;
        if (ray_query_enabled_) {
            device_extensions.push_back(VK_KHR_RAY_QUERY_EXTENSION_NAME);
            device_extensions.push_back(VK_KHR_ACCELERATION_STRUCTURE_EXTENSION_NAME);
            device_extensions.push_back(VK_KHR_DEFERRED_HOST_OPERATIONS_EXTENSION_NAME);
            enable12.bufferDeviceAddress = VK_TRUE;
            enable_as.accelerationStructure = VK_TRUE;
            enable_rq.rayQuery = VK_TRUE;
            enable12.pNext = &enable_as;
            enable_as.pNext = &enable_rq;
            device_info.pNext = &enable12;
        }
        // Bindless textures (render/bindless_textures.h): enabling the features costs nothing where unused.
        bindless_textures_enabled_ = devices_[chosen_].bindless_textures;
        if (bindless_textures_enabled_) {
            enable12.runtimeDescriptorArray = VK_TRUE;
            enable12.shaderSampledImageArrayNonUniformIndexing = VK_TRUE;
            enable12.descriptorBindingPartiallyBound = VK_TRUE;
            device_info.pNext = &enable12;
        }
        const DeviceInfo& chosen = devices_[chosen_];
        // RAYSTACK_DRIVER_MEMORY=1 leaves every allocation to the driver: for before/after measurements.
        const bool import_host_memory = chosen.type == VK_PHYSICAL_DEVICE_TYPE_CPU && chosen.host_pointer_alignment > 0 &&
                                        HostAllocation::supported() && !env_flag("RAYSTACK_DRIVER_MEMORY");
        if (import_host_memory)
            device_extensions.push_back(VK_EXT_EXTERNAL_MEMORY_HOST_EXTENSION_NAME); // needs only Vulkan 1.1's external memory
        device_info.enabledExtensionCount = static_cast<std::uint32_t>(device_extensions.size());
        device_info.ppEnabledExtensionNames = device_extensions.data();
        vk_check(vkCreateDevice(physical_device_, &device_info, nullptr, &device_), "vkCreateDevice");
        if (import_host_memory)
            host_pointer_properties_ = reinterpret_cast<PFN_vkGetMemoryHostPointerPropertiesEXT>(
                vkGetDeviceProcAddr(device_, "vkGetMemoryHostPointerPropertiesEXT"));
        vkGetDeviceQueue(device_, queue_family_, 0, &queue_);

        VkCommandPoolCreateInfo pool_info{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
        pool_info.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT | VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
        pool_info.queueFamilyIndex = queue_family_;
        vk_check(vkCreateCommandPool(device_, &pool_info, nullptr, &command_pool_), "vkCreateCommandPool");
    } catch (...) {
        release();
        throw;
    }
}

VulkanContext::~VulkanContext() { release(); }

void VulkanContext::release()
{
    if (device_) {
        vkDeviceWaitIdle(device_);
        if (command_pool_)
            vkDestroyCommandPool(device_, command_pool_, nullptr);
        vkDestroyDevice(device_, nullptr);
        device_ = VK_NULL_HANDLE;
        command_pool_ = VK_NULL_HANDLE;
    }
    if (surface_) {
        vkDestroySurfaceKHR(instance_, surface_, nullptr);
        surface_ = VK_NULL_HANDLE;
    }
    if (messenger_) {
        auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
            vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
        if (destroy)
            destroy(instance_, messenger_, nullptr);
        messenger_ = VK_NULL_HANDLE;
    }
    if (instance_) {
        vkDestroyInstance(instance_, nullptr);
        instance_ = VK_NULL_HANDLE;
    }
}

std::optional<std::uint32_t> VulkanContext::find_memory_type(std::uint32_t type_bits, VkMemoryPropertyFlags required) const
{
    VkPhysicalDeviceMemoryProperties mem;
    vkGetPhysicalDeviceMemoryProperties(physical_device_, &mem);
    for (std::uint32_t i = 0; i < mem.memoryTypeCount; ++i)
        if ((type_bits & (1u << i)) && (mem.memoryTypes[i].propertyFlags & required) == required)
            return i;
    return std::nullopt;
}

void VulkanContext::submit_and_wait(const std::function<void(VkCommandBuffer)>& record) const
{
    VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    alloc.commandPool = command_pool_;
    alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    alloc.commandBufferCount = 1;
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    vk_check(vkAllocateCommandBuffers(device_, &alloc, &cmd), "vkAllocateCommandBuffers");
    VkFence fence = VK_NULL_HANDLE;
    auto release = [&] {
        if (fence)
            vkDestroyFence(device_, fence, nullptr);
        vkFreeCommandBuffers(device_, command_pool_, 1, &cmd);
    };
    try {
        VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
        begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
        vk_check(vkBeginCommandBuffer(cmd, &begin), "vkBeginCommandBuffer");
        record(cmd);
        vk_check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
        VkFenceCreateInfo fence_info{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
        vk_check(vkCreateFence(device_, &fence_info, nullptr, &fence), "vkCreateFence");
        VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
        submit.commandBufferCount = 1;
        submit.pCommandBuffers = &cmd;
        vk_check(vkQueueSubmit(queue_, 1, &submit, fence), "vkQueueSubmit");
        // Dispatches are sized to finish in well under a second; ten minutes means the device is stuck. The
        // bound is that wide because llvmpipe JIT-compiles a shader at its first dispatch, inside this wait:
        // Mesa 25 lavapipe took up to 175 s for the raycast kernel on a loaded 2-core machine (empty shader cache).
        VkResult r = vkWaitForFences(device_, 1, &fence, VK_TRUE, 600ull * 1000 * 1000 * 1000);
        if (r == VK_TIMEOUT)
            throw GpuError("GPU work did not finish within 600 s");
        vk_check(r, "vkWaitForFences");
    } catch (...) {
        vkDeviceWaitIdle(device_);
        release();
        throw;
    }
    release();
}

} // namespace rs
