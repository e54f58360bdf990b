// glTF 2.0 (.gltf JSON with external or data-URI buffers, and .glb binary) into the scene model.
//
// What is read (section numbers are those of the glTF 2.0 specification, 2.0.1):
//  * The default scene (3.5.1 `scene`), else scenes[0], else, when the file has no scenes, every root
//    node. The node hierarchy (3.5.2, 3.5.3): `matrix` or TRS, world = parent x local.
//  * Triangle primitives (3.7.2.1): TRIANGLES, and TRIANGLE_STRIP / TRIANGLE_FAN turned into lists with
//    the spec's vertex order so the front faces stay front faces. POINTS and LINES are skipped (one
//    warning per mesh). POSITION must be float VEC3. NORMAL is used (renormalised) when it is float VEC3;
//    without it every triangle gets its own vertices with its face normal, as 3.7.2.1 demands flat
//    normals then. Zero or non-finite given normals are replaced by the area-weighted average of the
//    adjacent face normals. Indices may be u8, u16 or u32, or absent.
//    Accessors (3.6.2) honour byteOffset / byteStride and sparse substitution (3.6.2.3); every read is
//    checked against its bufferView and buffer.
//  * A glTF mesh becomes one rs::Mesh holding all its triangle primitives (triangle_materials tells them
//    apart), loaded once however many nodes use it; each node use is one rs::Instance.
//  * Materials (3.9): pbrMetallicRoughness factors, emissiveFactor, doubleSided, and the extensions
//    KHR_materials_emissive_strength, _specular, _ior, _transmission; _volume is accepted and ignored.
//    Textures (3.8) and KHR_texture_transform: gltf_textures.h; a missing or undecodable image is a
//    warning and its textures are dropped. TEXCOORD_0 and TEXCOORD_1 (float or normalized unsigned VEC2).
//    Primitives without a material get the glTF default material (3.9.6), appended once at the end.
//  * The first perspective camera met in a depth-first, children-in-order walk (3.10); orthographic
//    cameras are ignored with a warning.
//  * KHR_lights_punctual point, spot and directional lights on nodes.
//
// Errors throw SceneError with one line naming the file and the place (scene_error.h). What is left out
// while the rest still renders (points and lines, triangles with non-finite positions, optional
// extensions we do not know, skins, morph targets, orthographic cameras) is reported on `warnings`, one
// line each, prefixed with the file name, as are tinygltf's own warnings (e.g. a missing image file).
#pragma once

#include <filesystem>
#include <ostream>

#include "scene/scene.h"
#include "scene/scene_error.h"

namespace rs {

// The file is recognised as binary glTF by its first four bytes ("glTF", 4.4.2), whatever its extension.
Scene load_gltf(const std::filesystem::path& path, std::ostream& warnings);

} // namespace rs
