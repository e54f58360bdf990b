// Loads a scene file of any format raystack reads, chosen by its extension.
#pragma once

#include <filesystem>
#include <ostream>

#include "scene/scene.h"

namespace rs {

// .gltf and .glb: glTF 2.0; .json: the native format (json_scene_loader.h). Throws SceneError naming the file and the problem; warnings go to `warnings`.
Scene load_scene(const std::filesystem::path& path, std::ostream& warnings);

} // namespace rs
