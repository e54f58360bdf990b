// A small scene for the instancing tests (docs/instancing.md): one asymmetric mesh with smooth normals
// (a sphere with a bar through it) placed five times, by a translation, a rotation, a non-uniform scale, a
// mirror and a mirror with a rotation and non-uniform scale; a floor and an analytic sphere placed once; an
// emissive quad placed twice (which stays flattened, as emitters must). Header-only so that every test
// binary can use it.
#pragma once

#include <glm/gtc/matrix_transform.hpp>

#include "scene/scene.h"
#include "support/test_scenes.h"

namespace rs::test {

inline Mesh merged(const Mesh& a, const Mesh& b)
{
    Mesh m = a;
    const std::uint32_t base = std::uint32_t(m.positions.size());
    m.positions.insert(m.positions.end(), b.positions.begin(), b.positions.end());
    m.normals.insert(m.normals.end(), b.normals.begin(), b.normals.end());
    for (glm::uvec3 t : b.triangles)
        m.triangles.push_back(t + glm::uvec3(base));
    m.triangle_materials.insert(m.triangle_materials.end(), b.triangle_materials.begin(), b.triangle_materials.end());
    return m;
}

// The placements of the instanced mesh (mesh 1 of instanced_scene()).
inline std::vector<glm::mat4> instanced_scene_placements()
{
    using glm::mat4;
    using glm::vec3;
    const mat4 I(1.0f);
    return {
        glm::translate(I, vec3(-1.6f, 0.5f, -0.4f)),
        glm::rotate(glm::translate(I, vec3(0.0f, 0.5f, -0.6f)), glm::radians(40.0f), vec3(0, 1, 0)),
        glm::rotate(glm::scale(glm::translate(I, vec3(1.6f, 0.45f, -0.3f)), vec3(1.3f, 0.6f, 0.9f)), glm::radians(30.0f),
                    vec3(1, 0, 0)),
        glm::scale(glm::translate(I, vec3(-0.8f, 0.5f, 1.0f)), vec3(-1.0f, 1.0f, 1.0f)),
        glm::scale(glm::rotate(glm::translate(I, vec3(0.9f, 0.5f, 1.0f)), glm::radians(70.0f), glm::normalize(vec3(0.3f, 1, 0.2f))),
                   vec3(0.7f, 1.2f, -0.8f)),
    };
}

inline Scene instanced_scene()
{
    Scene scene;
    Material floor;
    floor.base_color = glm::vec3(0.6f);
    floor.metallic = 0.0f;
    Material lump;
    lump.base_color = glm::vec3(0.8f, 0.35f, 0.2f);
    lump.metallic = 0.0f;
    lump.roughness = 0.4f;
    Material lamp;
    lamp.base_color = glm::vec3(0.0f);
    lamp.emission = glm::vec3(4.0f, 3.5f, 3.0f);
    scene.materials = {floor, lump, lamp};

    add_mesh(scene, quad_mesh({-4.0f, 0.0f, 3.0f}, {8.0f, 0.0f, 0.0f}, {0.0f, 0.0f, -7.0f}, 0));
    const std::uint32_t mesh =
        add_mesh(scene, merged(sphere_mesh({0.0f, 0.0f, 0.0f}, 0.45f, 24, 12, 1), box_mesh({0.2f, -0.12f, -0.15f}, {0.8f, 0.12f, 0.15f}, 1)),
                 instanced_scene_placements()[0]);
    for (std::size_t i = 1; i < instanced_scene_placements().size(); ++i)
        scene.instances.push_back({mesh, instanced_scene_placements()[i]});
    const std::uint32_t lamp_mesh = add_mesh(scene, quad_mesh({-2.5f, 2.5f, -1.0f}, {0.6f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.6f}, 2));
    scene.instances.push_back({lamp_mesh, glm::translate(glm::mat4(1.0f), glm::vec3(4.0f, 0.0f, 0.0f))});

    Shape ball;
    ball.kind = Shape::Kind::sphere;
    ball.center = glm::vec3(0.0f, 0.35f, 1.9f);
    ball.radius = 0.35f;
    ball.material = 1;
    scene.shapes.push_back(ball);

    Light point;
    point.position = glm::vec3(1.5f, 3.0f, 2.5f);
    point.intensity = 12.0f;
    Light sun;
    sun.kind = Light::Kind::directional;
    sun.direction = glm::normalize(glm::vec3(-0.3f, -1.0f, -0.4f));
    sun.intensity = 1.5f;
    scene.lights = {point, sun};
    scene.camera = look_at({0.3f, 2.6f, 5.2f}, {0.0f, 0.4f, 0.2f}, {0.0f, 1.0f, 0.0f}, 45.0f);
    return scene;
}

} // namespace rs::test
