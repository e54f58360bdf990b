// glTF 2.0 (.gltf JSON with external or data-URI buffers, and .glb binary) into the scene model.
//
// What is read (section numbers are those of the glTF 2.0 specification, 2.0.1):
//  * The scene asked for (`--scene N`), else the default scene (3.5.1 `scene`), else scenes[0], else, when
//    the file has no scenes, every root node. The node hierarchy (3.5.2, 3.5.3): `matrix` or TRS, world = parent x local.
//  * Triangle primitives (3.7.2.1): TRIANGLES, and TRIANGLE_STRIP / TRIANGLE_FAN turned into lists with
//    the spec's vertex order so the front faces stay front faces. POINTS and LINES are skipped (one
//    warning per mesh). Vertex attributes in every accessor format 3.7.2.1 allows, and with
//    KHR_mesh_quantization the integer ones too (gltf_attributes.h): a POSITION in another format is an
//    error; NORMAL, TANGENT, TEXCOORD_n and COLOR_0 in another format are a warning and go unused. NORMAL is
//    renormalised; without it every triangle gets its own vertices with its face normal, as 3.7.2.1
//    demands flat normals then. Zero or non-finite given normals are replaced by the area-weighted average
//    of the adjacent face normals. TANGENT (renormalised, w the handedness) is used when NORMAL is given;
//    a primitive whose material has a normal texture and that lacks usable tangents gets MikkTSpace-style
//    generated ones (mesh_tangents.h). COLOR_0 is kept on the mesh and not rendered yet. Indices may be
//    u8, u16 or u32, or absent.
//    Accessors (3.6.2) honour byteOffset / byteStride and sparse substitution, with or without a
//    bufferView (3.6.2.3); every read is checked against its bufferView and buffer.
//  * A glTF mesh becomes one rs::Mesh holding all its triangle primitives (triangle_materials tells them
//    apart), loaded once however many nodes use it; each node use is one rs::Instance.
//  * Materials (3.9): pbrMetallicRoughness factors, emissiveFactor, doubleSided, and the extensions
//    KHR_materials_emissive_strength, _specular, _ior, _transmission, _volume (thicknessFactor and the
//    attenuation) and _clearcoat (factors and textures): docs/materials.md.
//    Textures (3.8) and KHR_texture_transform: gltf_textures.h; a missing or undecodable image is a
//    warning and its textures are dropped. TEXCOORD_0 and TEXCOORD_1.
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

#include <cstdint>
#include <filesystem>
#include <optional>
#include <ostream>

#include "scene/scene.h"
#include "scene/scene_error.h"

namespace rs {

// The file is recognised as binary glTF by its first four bytes ("glTF", 4.4.2), whatever its extension.
// `scene`: the index of the scene to load (`--scene N`) instead of the default one; out of range is an error.
Scene load_gltf(const std::filesystem::path& path, std::ostream& warnings, std::optional<std::uint32_t> scene = std::nullopt);

} // namespace rs
