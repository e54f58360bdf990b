// Vulkan error reporting: every call's VkResult is checked and a failure names the call.
#pragma once

#include <stdexcept>
#include <string>

#include <vulkan/vulkan.h>

namespace rs {

struct GpuError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

const char* vk_result_name(VkResult result);

inline void vk_check(VkResult result, const char* what)
{
    if (result != VK_SUCCESS)
        throw GpuError(std::string(what) + " failed: " + vk_result_name(result));
}

} // namespace rs
