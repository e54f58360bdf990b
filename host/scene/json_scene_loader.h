// raystack's native scene format: a JSON file (docs/scene-format.md documents every key, with a complete
// example) with a camera, render settings, an environment, materials in the classic model of the seed
// lecture (and the PBR parameters the path tracer reads), punctual and area lights, analytic spheres and
// planes, and glTF meshes placed with transforms.
//
// Errors throw SceneError with one line: the file, the JSON path of the offending value and the problem,
//   "scene.json: materials[2].ior: expected a number > 0".
// Unknown keys are errors too (a misspelt key would otherwise silently change the picture). Comments
// (// and /* */) are allowed. Notes (what an included glTF file brings that is not used) go to `warnings`.
#pragma once

#include <filesystem>
#include <ostream>

#include "scene/scene.h"
#include "scene/scene_error.h"

namespace rs {

Scene load_json_scene(const std::filesystem::path& path, std::ostream& warnings);

// The same, from text; relative paths inside (mesh files, environment maps) are relative to `base`, and
// `name` is what messages call the file.
Scene parse_json_scene(const std::string& text, const std::string& name, const std::filesystem::path& base,
                       std::ostream& warnings);

} // namespace rs
