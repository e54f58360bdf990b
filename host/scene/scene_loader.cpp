#include "scene/scene_loader.h"

#include <algorithm>
#include <cctype>

#include "scene/gltf_loader.h"
#include "scene/json_scene_loader.h"
#include "scene/scene_error.h"

namespace rs {

Scene load_scene(const std::filesystem::path& path, std::ostream& warnings, std::optional<std::uint32_t> gltf_scene)
{
    std::error_code ec;
    if (!std::filesystem::exists(path, ec))
        throw SceneError(path.string() + ": no such file");
    if (std::filesystem::is_directory(path, ec))
        throw SceneError(path.string() + ": is a folder, not a scene file");
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (ext == ".gltf" || ext == ".glb")
        return load_gltf(path, warnings, gltf_scene);
    if (gltf_scene && ext == ".json")
        throw SceneError(path.string() + ": --scene " + std::to_string(*gltf_scene) +
                         ": a native scene file has no glTF scenes to choose from (--scene selects one of a .gltf or .glb file's)");
    if (ext == ".json")
        return load_json_scene(path, warnings);
    throw SceneError(path.string() + ": unsupported scene format '" + ext + "' (raystack reads .gltf, .glb and .json)");
}

} // namespace rs
