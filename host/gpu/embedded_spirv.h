// SPIR-V of the compute shaders, compiled at build time and embedded in the binary (cmake/EmbedShaders.cmake).
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

namespace rs {
// The SPIR-V words of shaders/<name>.comp, or an empty vector when there is no such shader.
std::vector<std::uint32_t> embedded_spirv(std::string_view name);
} // namespace rs
