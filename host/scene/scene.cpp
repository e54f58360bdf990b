#include "scene/scene.h"

#include <cmath>

#include <glm/gtc/matrix_inverse.hpp>

namespace rs {

std::size_t Scene::triangle_count() const
{
    std::size_t n = 0;
    for (const Instance& inst : instances)
        n += meshes[inst.mesh].triangles.size();
    return n;
}

Bounds Scene::world_bounds() const
{
    Bounds b;
    for (const Instance& inst : instances)
        for (const glm::vec3& p : meshes[inst.mesh].positions)
            b.extend(glm::vec3(inst.object_to_world * glm::vec4(p, 1.0f)));
    for (const Shape& s : shapes) {
        Bounds sb = shape_bounds(s);
        if (!sb.empty()) {
            b.extend(sb.min);
            b.extend(sb.max);
        }
    }
    return b;
}

Bounds shape_bounds(const Shape& s)
{
    // Half extents per axis: a sphere's radius; a parallelogram's |u| + |v| per axis; an ellipse's
    // sqrt(u^2 + v^2) per axis (the extreme of cos(phi) u + sin(phi) v).
    glm::vec3 half(0.0f);
    switch (s.kind) {
    case Shape::Kind::sphere: half = glm::vec3(std::abs(s.radius)); break;
    case Shape::Kind::plane: half = glm::abs(s.u) + glm::abs(s.v); break;
    case Shape::Kind::disk: half = glm::sqrt(s.u * s.u + s.v * s.v); break;
    }
    // Widened by a few float ulps of the coordinates so that rounding never puts the surface outside.
    glm::vec3 slack = (glm::abs(s.center) + half) * 1e-6f;
    Bounds b;
    glm::vec3 lo = s.center - half - slack, hi = s.center + half + slack;
    auto finite = [](glm::vec3 x) { return std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z); };
    if (!finite(lo) || !finite(hi))
        return b;
    b.extend(lo);
    b.extend(hi);
    return b;
}

namespace {
// A tangent lies in the surface, so it transforms by the linear part itself (not the normals' inverse
// transpose). A mirroring transform flips cross(N, T) against the transformed bitangent, so w flips with it.
glm::vec4 world_tangent(const glm::mat3& linear, bool mirrored, glm::vec4 t)
{
    if (t.w == 0.0f)
        return glm::vec4(0.0f);
    glm::vec3 v = linear * glm::vec3(t);
    float len = glm::length(v);
    if (!(len > 0.0f) || !std::isfinite(len))
        return glm::vec4(0.0f);
    return glm::vec4(v / len, (t.w < 0.0f) != mirrored ? -1.0f : 1.0f);
}
} // namespace

TriangleSoup flatten(const Scene& scene) { return flatten(scene, scene.instances); }

TriangleSoup flatten(const Scene& scene, std::span<const Instance> instances)
{
    TriangleSoup soup;
    std::size_t n = 0;
    for (const Instance& inst : instances)
        n += scene.meshes[inst.mesh].triangles.size();
    soup.positions.reserve(3 * n);
    soup.normals.reserve(3 * n);
    soup.texcoords0.reserve(3 * n);
    soup.texcoords1.reserve(3 * n);
    soup.tangents.reserve(3 * n);
    soup.materials.reserve(n);
    for (const Instance& inst : instances) {
        const Mesh& mesh = scene.meshes[inst.mesh];
        // Normals transform with the inverse transpose of the linear part; a mirroring transform
        // (negative determinant) flips the winding, so the vertex order is swapped to keep the front face.
        glm::mat3 linear(inst.object_to_world);
        glm::mat3 normal_matrix = glm::inverseTranspose(linear);
        bool mirrored = glm::determinant(linear) < 0.0f;
        const bool has_uv0 = mesh.texcoords0.size() == mesh.positions.size();
        const bool has_uv1 = mesh.texcoords1.size() == mesh.positions.size();
        const bool has_tangents = mesh.tangents.size() == mesh.positions.size();
        std::vector<glm::vec3> world_p(mesh.positions.size());
        std::vector<glm::vec3> world_n(mesh.positions.size());
        for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
            world_p[i] = glm::vec3(inst.object_to_world * glm::vec4(mesh.positions[i], 1.0f));
            glm::vec3 n = normal_matrix * mesh.normals[i];
            float len = glm::length(n);
            world_n[i] = len > 0.0f ? n / len : glm::vec3(0.0f, 0.0f, 1.0f);
        }
        for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
            glm::uvec3 tri = mesh.triangles[t];
            if (mirrored)
                std::swap(tri.y, tri.z);
            for (int k = 0; k < 3; ++k) {
                soup.positions.push_back(world_p[tri[k]]);
                soup.normals.push_back(world_n[tri[k]]);
                soup.texcoords0.push_back(has_uv0 ? mesh.texcoords0[tri[k]] : glm::vec2(0.0f));
                soup.texcoords1.push_back(has_uv1 ? mesh.texcoords1[tri[k]] : glm::vec2(0.0f));
                soup.tangents.push_back(has_tangents ? world_tangent(linear, mirrored, mesh.tangents[tri[k]]) : glm::vec4(0.0f));
            }
            soup.materials.push_back(mesh.triangle_materials[t]);
        }
    }
    return soup;
}

} // namespace rs
