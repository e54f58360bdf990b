// The head-on quad of the texture and normal-map GPU tests: the quad (-1, -1, 0) to (1, 1, 0) seen from
// (0, 0, 3) with half the image height covering 1.2 m at the quad (aspect 1). Rendering it once on the GPU,
// and comparing the GPU image with the expected one pixel by pixel on the quad's interior. Header-only so
// that every test binary can use it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include <gtest/gtest.h>

#include "gpu/vulkan_context.h"
#include "image/image.h"
#include "packed/packed_scene.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace rs::test {

// The quad (-1, -1, 0) to (1, 1, 0), facing +z, with u = x + 1, v = 1 - y (so uv spans [0, 2]: a texture
// repeats twice) in TEXCOORD set `texcoord` (0 or 1) and a constant in the other set, which would show as
// one flat colour if the wrong set were read.
inline Mesh textured_quad_mesh(std::uint32_t texcoord)
{
    Mesh mesh;
    mesh.positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
    mesh.normals.assign(4, glm::vec3(0, 0, 1));
    for (glm::vec3 p : mesh.positions) {
        (texcoord == 1 ? mesh.texcoords1 : mesh.texcoords0).push_back(glm::vec2(p.x + 1.0f, 1.0f - p.y));
        (texcoord == 1 ? mesh.texcoords0 : mesh.texcoords1).push_back(glm::vec2(0.3f, 0.7f));
    }
    mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
    mesh.triangle_materials = {0, 0};
    return mesh;
}

// The camera at (0, 0, 3) looking down -z whose half image height covers 1.2 m at the quad's plane z = 0
// (quad_plane_point below).
inline Camera quad_camera()
{
    Camera camera;
    camera.camera_to_world[3] = glm::vec4(0, 0, 3, 1);
    camera.yfov = 2.0f * std::atan(1.2f / 3.0f);
    return camera;
}

// quad_camera, and a directional light of intensity 1 shining along `light_direction`.
inline void add_quad_light_and_camera(Scene& scene, glm::vec3 light_direction)
{
    Light light;
    light.kind = Light::Kind::directional;
    light.direction = light_direction;
    light.intensity = 1.0f;
    scene.lights.push_back(light);
    scene.camera = quad_camera();
}

// One sample per pixel of `integrator` on the GPU. The buffer texture path unless told otherwise: these
// checks hold the shader's float filtering to float tolerances, where a device's hardware filtering (the
// bindless path that `auto` takes on Mesa 25) has 8-bit weights; BindlessTexturesGpu.* checks that path.
inline Image render_once(const VulkanContext& context, const PackedScene& packed, const std::string& integrator,
                         const gpu::FrameParams& frame, TexturePath textures = TexturePath::buffers)
{
    Renderer renderer(context, packed, integrator, frame, textures);
    renderer.add_samples(1);
    return renderer.mean();
}

// Where the centre ray of pixel (x, y) of a size x size image from quad_camera meets the quad's plane z = 0:
// 1.2 times the pixel centre's NDC (the camera's half height there, aspect 1).
inline glm::vec2 quad_plane_point(std::uint32_t x, std::uint32_t y, std::uint32_t size)
{
    return 1.2f * glm::vec2(2.0f * (float(x) + 0.5f) / float(size) - 1.0f, 1.0f - 2.0f * (float(y) + 0.5f) / float(size));
}

// Every third pixel (x = 1, 4, ..., y = 2, 5, ...) of a size x size image whose centre ray meets the quad more
// than 0.03 inside its edges, with the texture coordinates (s, t, 1) = transform (u, v, 1) of the point it
// meets (u = x + 1, v = 1 - y there): visit(x, y, st).
template <typename Visit>
void for_each_quad_texture_sample(std::uint32_t size, const glm::mat3& transform, Visit visit)
{
    for (std::uint32_t y = 2; y < size; y += 3)
        for (std::uint32_t x = 1; x < size; x += 3) {
            const glm::vec2 p = quad_plane_point(x, y, size);
            if (std::abs(p.x) > 0.97f || std::abs(p.y) > 0.97f)
                continue;
            visit(x, y, glm::vec2(transform * glm::vec3(p.x + 1.0f, 1.0f - p.y, 1.0f)));
        }
}

struct QuadPixelCheck {
    std::size_t checked = 0;
    std::size_t failed = 0;
    double contrast = 0.0; // the largest contrast_of over the checked pixels
};

// Every other pixel of a size x size image whose centre ray meets the quad more than 0.05 inside its edges
// (nearer, the two sides may decide the edge differently). A pixel fails when a channel of `got` differs
// from `expected` by more than 2e-3 relative plus `absolute`; the first five failures are test failures
// that say describe(x, y, got, want) (a string).
template <typename Describe, typename Contrast>
QuadPixelCheck check_quad_pixels(const Image& got_image, const Image& expected, std::uint32_t size, float absolute,
                                 Describe describe, Contrast contrast_of)
{
    QuadPixelCheck c;
    for (std::uint32_t y = 1; y < size; y += 2)
        for (std::uint32_t x = 1; x < size; x += 2) {
            const glm::vec2 p = quad_plane_point(x, y, size);
            if (std::abs(p.x) > 0.95f || std::abs(p.y) > 0.95f)
                continue;
            glm::vec3 got = got_image.at(x, y), want = expected.at(x, y);
            ++c.checked;
            bool bad = false;
            for (int k = 0; k < 3; ++k)
                bad = bad || !(std::abs(got[k] - want[k]) <= 2e-3f * want[k] + absolute);
            c.failed += bad;
            if (bad && c.failed <= 5)
                ADD_FAILURE() << "pixel " << x << "," << y << ": " << describe(x, y, got, want);
            c.contrast = std::max(c.contrast, double(contrast_of(x, y, want)));
        }
    return c;
}

} // namespace rs::test
