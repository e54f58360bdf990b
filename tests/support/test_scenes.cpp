#include "support/test_scenes.h"

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace rs::test {

std::uint32_t add_mesh(Scene& scene, Mesh mesh, glm::mat4 transform)
{
    scene.meshes.push_back(std::move(mesh));
    scene.instances.push_back({std::uint32_t(scene.meshes.size() - 1), transform});
    return std::uint32_t(scene.meshes.size() - 1);
}

Mesh quad_mesh(glm::vec3 corner, glm::vec3 u, glm::vec3 v, std::uint32_t material)
{
    Mesh m;
    glm::vec3 n = glm::normalize(glm::cross(u, v));
    m.positions = {corner, corner + u, corner + u + v, corner + v};
    m.normals = {n, n, n, n};
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    m.triangle_materials = {material, material};
    return m;
}

Mesh box_mesh(glm::vec3 lo, glm::vec3 hi, std::uint32_t material)
{
    Mesh box;
    glm::vec3 d = hi - lo;
    const Mesh faces[] = {
        quad_mesh(lo, {0, 0, d.z}, {0, d.y, 0}, material),                   // -x
        quad_mesh({hi.x, lo.y, lo.z}, {0, d.y, 0}, {0, 0, d.z}, material),   // +x
        quad_mesh(lo, {d.x, 0, 0}, {0, 0, d.z}, material),                   // -y
        quad_mesh({lo.x, hi.y, lo.z}, {0, 0, d.z}, {d.x, 0, 0}, material),   // +y
        quad_mesh(lo, {0, d.y, 0}, {d.x, 0, 0}, material),                   // -z
        quad_mesh({lo.x, lo.y, hi.z}, {d.x, 0, 0}, {0, d.y, 0}, material),   // +z
    };
    for (const Mesh& f : faces) {
        std::uint32_t base = std::uint32_t(box.positions.size());
        box.positions.insert(box.positions.end(), f.positions.begin(), f.positions.end());
        box.normals.insert(box.normals.end(), f.normals.begin(), f.normals.end());
        for (glm::uvec3 t : f.triangles)
            box.triangles.push_back(t + glm::uvec3(base));
        box.triangle_materials.insert(box.triangle_materials.end(), f.triangle_materials.begin(), f.triangle_materials.end());
    }
    return box;
}

Mesh sphere_mesh(glm::vec3 center, float radius, int slices, int stacks, std::uint32_t material)
{
    Mesh m;
    const float pi = 3.14159265358979f;
    for (int j = 0; j <= stacks; ++j) {
        float theta = pi * float(j) / float(stacks);
        for (int i = 0; i <= slices; ++i) {
            float phi = 2.0f * pi * float(i) / float(slices);
            glm::vec3 n(std::sin(theta) * std::cos(phi), std::cos(theta), -std::sin(theta) * std::sin(phi));
            m.positions.push_back(center + radius * n);
            m.normals.push_back(n);
        }
    }
    for (int j = 0; j < stacks; ++j)
        for (int i = 0; i < slices; ++i) {
            std::uint32_t a = j * (slices + 1) + i, b = a + slices + 1;
            if (j != 0)
                m.triangles.push_back({a, b, a + 1});
            if (j != stacks - 1)
                m.triangles.push_back({a + 1, b, b + 1});
        }
    m.triangle_materials.assign(m.triangles.size(), material);
    return m;
}

Camera look_at(glm::vec3 eye, glm::vec3 target, glm::vec3 up, float yfov_degrees)
{
    Camera c;
    c.camera_to_world = glm::inverse(glm::lookAt(eye, target, up));
    c.yfov = glm::radians(yfov_degrees);
    return c;
}

Material matte_material()
{
    Material m;
    m.metallic = 0.0f;
    m.specular = 0.0f;
    m.roughness = 1.0f;
    return m;
}

Scene showcase_scene()
{
    Scene s;
    Material floor;
    floor.name = "floor";
    floor.base_color = {0.8f, 0.8f, 0.8f};
    floor.metallic = 0.0f;
    Material red;
    red.name = "red plastic";
    red.base_color = {0.8f, 0.1f, 0.1f};
    red.metallic = 0.0f;
    red.roughness = 0.3f;
    Material gold;
    gold.name = "gold";
    gold.base_color = {1.0f, 0.77f, 0.33f};
    gold.metallic = 1.0f;
    gold.roughness = 0.4f;
    Material lamp;
    lamp.name = "lamp";
    lamp.base_color = glm::vec3(0.0f);
    lamp.emission = {4.0f, 3.5f, 3.0f};
    s.materials = {floor, red, gold, lamp};
    add_mesh(s, quad_mesh({-4, 0, 4}, {8, 0, 0}, {0, 0, -8}, 0));
    add_mesh(s, box_mesh({-1.6f, 0, -0.6f}, {-0.4f, 1.2f, 0.6f}, 1));
    add_mesh(s, sphere_mesh({1.0f, 0.7f, 0.0f}, 0.7f, 24, 12, 2));
    add_mesh(s, quad_mesh({-1, 2.5f, -2}, {2, 0, 0}, {0, -1, -0.5f}, 3));
    Light point;
    point.position = {2.0f, 3.0f, 2.0f};
    point.intensity = 12.0f;
    Light spot;
    spot.kind = Light::Kind::spot;
    spot.position = {-2.0f, 3.0f, 1.0f};
    spot.direction = glm::normalize(glm::vec3(0.5f, -1.0f, -0.3f));
    spot.color = {0.3f, 0.5f, 1.0f};
    spot.intensity = 20.0f;
    spot.inner_cone = 0.2f;
    spot.outer_cone = 0.5f;
    Light sun;
    sun.kind = Light::Kind::directional;
    sun.direction = glm::normalize(glm::vec3(-0.3f, -1.0f, -0.4f));
    sun.intensity = 0.3f;
    s.lights = {point, spot, sun};
    s.camera = look_at({0.0f, 2.0f, 5.0f}, {0.0f, 0.6f, 0.0f}, {0, 1, 0}, 45.0f);
    return s;
}

} // namespace rs::test
