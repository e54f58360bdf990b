// Small scenes built in code for the tests: meshes, materials, lights and a camera.
#pragma once

#include "scene/scene.h"

namespace rs::test {

// Adds a mesh instanced once with identity transform; returns its index.
std::uint32_t add_mesh(Scene& scene, Mesh mesh, glm::mat4 transform = glm::mat4(1.0f));
Mesh quad_mesh(glm::vec3 corner, glm::vec3 edge_u, glm::vec3 edge_v, std::uint32_t material); // front: u x v
Mesh box_mesh(glm::vec3 min, glm::vec3 max, std::uint32_t material);                         // faces outwards
Mesh sphere_mesh(glm::vec3 center, float radius, int slices, int stacks, std::uint32_t material);
Camera look_at(glm::vec3 eye, glm::vec3 target, glm::vec3 up, float yfov_degrees);
// White, no metal, no specular layer, roughness 1: raycast's radiance is then linear in the base colour
// (host/scene/material.h), so a base-colour texel is a pixel's ratio to the same pixel rendered untextured.
Material matte_material();

// A floor, a box, a smooth sphere and an emissive quad; a point, a spot and a directional light.
Scene showcase_scene();

} // namespace rs::test
