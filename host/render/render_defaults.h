// Choices `raystack render` and `raystack view` make the same way, so that both give the same image.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <glm/glm.hpp>

#include "scene/scene.h"
#include "scene/scene_defaults.h"

namespace rs {

// The image size: what was asked, the missing side from the camera's aspect ratio, else 512 wide.
glm::uvec2 image_size(std::optional<std::uint32_t> width, std::optional<std::uint32_t> height, const Camera& camera);

// The lights an integrator needs (complete_scene): the path tracer samples emissive surfaces and the
// environment itself, so it gets a stand-in point light only where nothing else lights the scene.
LightSources light_sources(const std::string& integrator);

} // namespace rs
