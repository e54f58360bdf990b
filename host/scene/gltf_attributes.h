// The accessor formats glTF 2.0 allows for each vertex attribute (3.7.2.1, the attribute table), widened by
// KHR_mesh_quantization when the file uses that extension, and how their components decode to floats
// (3.11: normalized integers map to [0, 1] or [-1, 1]; other integers keep their value).
//
//   semantic     core glTF 2.0                                  KHR_mesh_quantization adds
//   POSITION     float VEC3                                     (unsigned) byte / short VEC3, normalized or not
//   NORMAL       float VEC3                                     byte / short normalized VEC3
//   TANGENT      float VEC4                                     byte / short normalized VEC4
//   TEXCOORD_n   float, unsigned byte / short normalized VEC2   (unsigned) byte / short VEC2, normalized or not
//   COLOR_n      float, unsigned byte / short normalized VEC3 or VEC4
#pragma once

#include <cstddef>
#include <string>

namespace rs {

enum class AttributeSemantic { position, normal, tangent, texcoord, color };

// Whether an accessor of this type (TINYGLTF_TYPE_*), componentType (5120 to 5126) and normalized flag may
// hold the semantic. `normalized` is not looked at for floats.
bool attribute_format_allowed(AttributeSemantic semantic, int type, int component_type, bool normalized, bool quantization);

// The formats allowed, as words for an error or warning: "float VEC3", "float, normalized unsigned byte or
// normalized unsigned short VEC2", ...
std::string allowed_attribute_formats(AttributeSemantic semantic, bool quantization);

// Bytes of one component of a componentType, 0 for an unknown one.
std::size_t component_bytes(int component_type);

// Components of an accessor type (SCALAR 1 ... VEC4 4), 0 for matrices and unknown types.
std::size_t component_count(int type);

// One little-endian component (3.6.1.1) as a float: c / 255, c / 65535 for normalized unsigned bytes and
// shorts, max(c / 127, -1) and max(c / 32767, -1) for normalized signed ones (3.11), the value itself
// otherwise.
float decode_component(const unsigned char* bytes, int component_type, bool normalized);

} // namespace rs
