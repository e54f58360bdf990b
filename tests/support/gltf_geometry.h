// The geometry part of the small glTF files the CLI tests write: the positions and indices of the meshes in
// one buffer given as a base64 data URI (glTF 2.0, 3.6: buffers, buffer views, accessors), made from the
// values themselves rather than from encoded bytes. Header-only so that every test binary can use it.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "support/test_support.h"

namespace rs::test {

using GltfPosition = std::array<float, 3>;

// The triangle (0, 0, 0), (1, 0, 0), (0, 1, 0), facing +z.
inline const std::vector<GltfPosition> unit_triangle = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};

// The members "buffers", "bufferViews" and "accessors" (with no comma after them): one buffer of `positions`
// (float3) then `indices` (u16, the buffer padded to a multiple of 4 bytes), buffer view 0 the positions and
// view 1 the indices; accessor 0 the positions with their bounds, accessor 1 + i the first index_counts[i]
// indices (one accessor of all of them when index_counts is empty). Values are little-endian, as glTF
// requires, which the machines the tests run on are.
inline std::string gltf_geometry(const std::vector<GltfPosition>& positions, const std::vector<std::uint16_t>& indices,
                                 std::vector<std::size_t> index_counts = {})
{
    if (index_counts.empty())
        index_counts.push_back(indices.size());
    const std::size_t position_bytes = positions.size() * sizeof(GltfPosition), index_bytes = indices.size() * 2;
    std::vector<unsigned char> bytes((position_bytes + index_bytes + 3) / 4 * 4, 0);
    std::memcpy(bytes.data(), positions.data(), position_bytes);
    std::memcpy(bytes.data() + position_bytes, indices.data(), index_bytes);
    GltfPosition lo = positions.at(0), hi = positions.at(0);
    for (const GltfPosition& p : positions)
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::min(lo[k], p[k]);
            hi[k] = std::max(hi[k], p[k]);
        }
    std::ostringstream json;
    json << R"(  "buffers": [{"byteLength": )" << bytes.size() << R"(, "uri": "data:application/octet-stream;base64,)"
         << base64(bytes) << R"("}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": )" << position_bytes
         << R"(}, {"buffer": 0, "byteOffset": )" << position_bytes << R"(, "byteLength": )" << index_bytes << R"(}],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": )" << positions.size() << R"(, "type": "VEC3", "min": [)"
         << lo[0] << "," << lo[1] << "," << lo[2] << "], \"max\": [" << hi[0] << "," << hi[1] << "," << hi[2] << "]}";
    for (std::size_t count : index_counts)
        json << R"(,
    {"bufferView": 1, "componentType": 5123, "count": )" << count << R"(, "type": "SCALAR"})";
    json << "]";
    return json.str();
}

} // namespace rs::test
