// Loads a scene file of any format raystack reads, chosen by its extension.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <ostream>

#include "scene/scene.h"

namespace rs {

// .gltf and .glb: glTF 2.0; .json: the native format (json_scene_loader.h). Throws SceneError naming the file and the problem; warnings go to `warnings`.
//
// `gltf_scene` (`--scene N`): which of a glTF file's scenes to load instead of its default one; naming it for
// a native scene file is an error.
Scene load_scene(const std::filesystem::path& path, std::ostream& warnings, std::optional<std::uint32_t> gltf_scene = std::nullopt);

} // namespace rs
