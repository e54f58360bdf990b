#include "scene/mesh_tangents.h"

#include <array>
#include <cmath>
#include <cstring>
#include <unordered_map>
#include <vector>

namespace rs {
namespace {

bool finite(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

glm::vec3 project_normalised(glm::vec3 v, glm::vec3 n)
{
    glm::vec3 p = v - n * glm::dot(n, v);
    float len = glm::length(p);
    return len > 0.0f && std::isfinite(len) ? p / len : glm::vec3(0.0f);
}

// A unit vector perpendicular to the unit n (Duff et al., "Building an Orthonormal Basis, Revisited",
// JCGT 6(1), 2017).
glm::vec3 any_perpendicular(glm::vec3 n)
{
    float sign = std::copysign(1.0f, n.z);
    float a = -1.0f / (sign + n.z);
    float b = n.x * n.y * a;
    return glm::vec3(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
}

// The bytes of a vertex's position, normal and texture coordinate: MikkTSpace welds by value.
struct WeldKey {
    std::array<float, 8> v;
    bool operator==(const WeldKey& o) const { return std::memcmp(v.data(), o.v.data(), sizeof(v)) == 0; }
};

struct WeldHash {
    std::size_t operator()(const WeldKey& k) const
    {
        std::uint64_t h = 1469598103934665603ull; // FNV-1a
        const auto* bytes = reinterpret_cast<const unsigned char*>(k.v.data());
        for (std::size_t i = 0; i < sizeof(k.v); ++i)
            h = (h ^ bytes[i]) * 1099511628211ull;
        return std::size_t(h);
    }
};

void duplicate_vertex(Mesh& mesh, std::uint32_t v)
{
    auto copy = [&](auto& array) {
        if (array.size() > v)
            array.push_back(array[v]);
    };
    copy(mesh.positions);
    copy(mesh.normals);
    copy(mesh.texcoords0);
    copy(mesh.texcoords1);
    copy(mesh.colors);
    copy(mesh.tangents);
}

} // namespace

void generate_tangents(Mesh& mesh, std::size_t first_vertex, std::size_t first_triangle, std::uint32_t texcoord_set)
{
    const std::vector<glm::vec2>& uv = texcoord_set == 0 ? mesh.texcoords0 : mesh.texcoords1;
    const std::size_t nv = mesh.positions.size();
    if (uv.size() != nv || mesh.normals.size() != nv || first_vertex > nv || first_triangle > mesh.triangles.size())
        return;
    mesh.tangents.resize(nv, glm::vec4(0.0f));

    // 1. Weld by value (signed zeros are folded so that -0 and +0 weld too).
    const std::size_t count = nv - first_vertex;
    std::vector<std::uint32_t> weld(count);
    std::unordered_map<WeldKey, std::uint32_t, WeldHash> ids;
    ids.reserve(count);
    for (std::size_t i = 0; i < count; ++i) {
        std::size_t v = first_vertex + i;
        WeldKey key{{mesh.positions[v].x, mesh.positions[v].y, mesh.positions[v].z, mesh.normals[v].x, mesh.normals[v].y,
                     mesh.normals[v].z, uv[v].x, uv[v].y}};
        for (float& f : key.v)
            f += 0.0f;
        weld[i] = ids.emplace(key, std::uint32_t(ids.size())).first->second;
    }

    // 2, 3. Angle-weighted sums per welded vertex and orientation (index 2 * weld + (negative ? 1 : 0)).
    std::vector<glm::vec3> sum(2 * ids.size(), glm::vec3(0.0f));
    const std::size_t nt = mesh.triangles.size();
    std::vector<signed char> orientation(nt - first_triangle, 0); // +1, -1, or 0 for no texture-space area
    for (std::size_t f = first_triangle; f < nt; ++f) {
        glm::uvec3 tri = mesh.triangles[f];
        glm::vec3 p[3] = {mesh.positions[tri.x], mesh.positions[tri.y], mesh.positions[tri.z]};
        glm::vec2 st[3] = {uv[tri.x], uv[tri.y], uv[tri.z]};
        glm::vec3 d1 = p[1] - p[0], d2 = p[2] - p[0];
        glm::vec2 t1 = st[1] - st[0], t2 = st[2] - st[0];
        // Twice the signed texture-space area in glTF's (s, t); in MikkTSpace's (s, 1 - t) it is negated.
        float area2 = t1.x * t2.y - t1.y * t2.x;
        glm::vec3 os = d1 * t2.y - d2 * t1.y; // area2 * dp/ds
        if (!(std::abs(area2) > 0.0f) || !std::isfinite(area2) || !finite(os) || !(glm::length(os) > 0.0f))
            continue;
        glm::vec3 dpds = glm::normalize(os) * (area2 > 0.0f ? 1.0f : -1.0f);
        bool negative = area2 > 0.0f; // orientation-preserving in MikkTSpace's frame when -area2 > 0
        orientation[f - first_triangle] = negative ? -1 : 1;
        for (int k = 0; k < 3; ++k) {
            std::uint32_t v = tri[k];
            glm::vec3 n = mesh.normals[v];
            glm::vec3 t = project_normalised(dpds, n);
            glm::vec3 e1 = project_normalised(p[(k + 1) % 3] - p[k], n);
            glm::vec3 e2 = project_normalised(p[(k + 2) % 3] - p[k], n);
            float angle = std::acos(glm::clamp(glm::dot(e1, e2), -1.0f, 1.0f));
            sum[2 * weld[v - first_vertex] + (negative ? 1 : 0)] += angle * t;
        }
    }
    std::vector<glm::vec3> tangent(sum.size());
    std::vector<bool> has(sum.size());
    for (std::size_t g = 0; g < sum.size(); ++g) {
        float len = glm::length(sum[g]);
        has[g] = len > 0.0f && std::isfinite(len);
        tangent[g] = has[g] ? sum[g] / len : glm::vec3(0.0f);
    }

    // 4, 5. Each corner takes its vertex's tangent of its triangle's orientation; a vertex seen with both
    // orientations gets a copy for the second.
    std::vector<std::array<std::int64_t, 2>> copy_of(count, {-1, -1}); // vertex index per orientation
    for (std::size_t f = first_triangle; f < nt; ++f) {
        glm::uvec3& tri = mesh.triangles[f];
        for (int k = 0; k < 3; ++k) {
            std::uint32_t v = tri[k];
            std::size_t local = v - first_vertex;
            std::size_t g = weld[local];
            int o = orientation[f - first_triangle];
            if (o == 0) // no texture-space area: whichever orientation the vertex has, positive first
                o = has[2 * g] || !has[2 * g + 1] ? 1 : -1;
            int slot = o > 0 ? 0 : 1;
            glm::vec3 t = tangent[2 * g + std::size_t(slot)];
            if (!has[2 * g + std::size_t(slot)])
                t = any_perpendicular(mesh.normals[v]);
            glm::vec4 value(t, float(o));
            std::array<std::int64_t, 2>& copies = copy_of[local];
            if (copies[slot] < 0) {
                if (copies[1 - slot] < 0) {
                    copies[slot] = v;
                    mesh.tangents[v] = value;
                } else {
                    duplicate_vertex(mesh, v);
                    copies[slot] = std::int64_t(mesh.positions.size() - 1);
                    mesh.tangents.back() = value;
                }
            }
            tri[k] = std::uint32_t(copies[slot]);
        }
    }
    for (std::size_t i = 0; i < count; ++i)
        if (copy_of[i][0] < 0 && copy_of[i][1] < 0) // used by no triangle
            mesh.tangents[first_vertex + i] = glm::vec4(any_perpendicular(mesh.normals[first_vertex + i]), 1.0f);
}

} // namespace rs
