#include "scene/gltf_attributes.h"

#include <algorithm>
#include <cstdint>
#include <cstring>

#include <tiny_gltf.h>

namespace rs {
namespace {

constexpr int byte_ = TINYGLTF_COMPONENT_TYPE_BYTE;
constexpr int ubyte = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
constexpr int short_ = TINYGLTF_COMPONENT_TYPE_SHORT;
constexpr int ushort = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
constexpr int float_ = TINYGLTF_COMPONENT_TYPE_FLOAT;

bool small_integer(int c) { return c == byte_ || c == ubyte || c == short_ || c == ushort; }

} // namespace

bool attribute_format_allowed(AttributeSemantic semantic, int type, int component_type, bool normalized, bool quantization)
{
    switch (semantic) {
    case AttributeSemantic::position:
        return type == TINYGLTF_TYPE_VEC3 && (component_type == float_ || (quantization && small_integer(component_type)));
    case AttributeSemantic::normal:
    case AttributeSemantic::tangent:
        return type == (semantic == AttributeSemantic::normal ? TINYGLTF_TYPE_VEC3 : TINYGLTF_TYPE_VEC4) &&
               (component_type == float_ || (quantization && normalized && (component_type == byte_ || component_type == short_)));
    case AttributeSemantic::texcoord:
        return type == TINYGLTF_TYPE_VEC2 &&
               (component_type == float_ || (normalized && (component_type == ubyte || component_type == ushort)) ||
                (quantization && small_integer(component_type)));
    case AttributeSemantic::color:
        return (type == TINYGLTF_TYPE_VEC3 || type == TINYGLTF_TYPE_VEC4) &&
               (component_type == float_ || (normalized && (component_type == ubyte || component_type == ushort)));
    }
    return false;
}

std::string allowed_attribute_formats(AttributeSemantic semantic, bool quantization)
{
    switch (semantic) {
    case AttributeSemantic::position:
        return quantization ? "float, (normalized) byte, unsigned byte, short or unsigned short VEC3" : "float VEC3";
    case AttributeSemantic::normal:
        return quantization ? "float, normalized byte or normalized short VEC3" : "float VEC3";
    case AttributeSemantic::tangent:
        return quantization ? "float, normalized byte or normalized short VEC4" : "float VEC4";
    case AttributeSemantic::texcoord:
        return quantization ? "float, (normalized) byte, unsigned byte, short or unsigned short VEC2"
                            : "float, normalized unsigned byte or normalized unsigned short VEC2";
    case AttributeSemantic::color:
        return "float, normalized unsigned byte or normalized unsigned short VEC3 or VEC4";
    }
    return {};
}

std::size_t component_bytes(int component_type)
{
    switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
    }
}

std::size_t component_count(int type)
{
    switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    default: return 0;
    }
}

float decode_component(const unsigned char* p, int component_type, bool normalized)
{
    switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
        std::int8_t v;
        std::memcpy(&v, p, 1);
        return normalized ? std::max(float(v) / 127.0f, -1.0f) : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? float(*p) / 255.0f : float(*p);
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
        std::int16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? std::max(float(v) / 32767.0f, -1.0f) : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        std::uint16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? float(v) / 65535.0f : float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        std::uint32_t v;
        std::memcpy(&v, p, 4);
        return float(v);
    }
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        float v;
        std::memcpy(&v, p, 4);
        return v;
    }
    default: return 0.0f;
    }
}

} // namespace rs
