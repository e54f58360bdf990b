// The one exception type scene loading throws.
//
// A message is a single line that a user can act on without a debugger: it starts with the file as the
// user named it, then the place inside the file in the file format's own terms, then the problem, e.g.
//   "scene.gltf: meshes[0].primitives[1]: index 812 in accessors[3] out of range for 24 vertices".
// The command-line front end prints it as is, so no stack of causes is kept.
#pragma once

#include <stdexcept>
#include <string>

namespace rs {

struct SceneError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

} // namespace rs
