// A CPU texture lookup, independent of the shaders (shaders/lib/textures.glsl), for tests to compute the
// texel values a render should show. Header-only so that every test binary can use it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace rs::test {

// A texel index under a wrap mode over n texels, as OpenGL 4.6 (8.14.2, table 8.20) defines them: REPEAT
// i mod n, CLAMP_TO_EDGE clamp(i, 0, n - 1), MIRRORED_REPEAT (n - 1) - mirror((i mod 2n) - n), mirror(a) =
// a >= 0 ? a : -(1 + a).
inline long wrap_index(long i, long n, Texture::Wrap mode)
{
    if (mode == Texture::Wrap::clamp)
        return std::clamp(i, 0L, n - 1);
    if (mode == Texture::Wrap::mirror) {
        long a = ((i % (2 * n)) + 2 * n) % (2 * n) - n;
        return (n - 1) - (a >= 0 ? a : -(1 + a));
    }
    return ((i % n) + n) % n;
}

// Level 0 of t at st: bilinear filtering with texel centres at (i + 1/2) / size (OpenGL's GL_LINEAR), or
// the texel containing st for NEAREST; the texture's own wrap modes.
inline glm::vec3 texture_lookup(const Texture& t, glm::vec2 st)
{
    const long w = long(t.width), h = long(t.height);
    auto texel = [&](long x, long y) {
        x = wrap_index(x, w, t.wrap_s);
        y = wrap_index(y, h, t.wrap_t);
        const std::uint8_t* p = &t.rgba[4 * std::size_t(y * w + x)];
        return glm::dvec3(p[0], p[1], p[2]) / 255.0;
    };
    if (t.nearest)
        return glm::vec3(texel(long(std::floor(double(st.x) * double(w))), long(std::floor(double(st.y) * double(h)))));
    double x = double(st.x) * double(w) - 0.5, y = double(st.y) * double(h) - 0.5;
    double x0 = std::floor(x), y0 = std::floor(y), fx = x - x0, fy = y - y0;
    long i = long(x0), j = long(y0);
    glm::dvec3 top = texel(i, j) * (1 - fx) + texel(i + 1, j) * fx;
    glm::dvec3 bottom = texel(i, j + 1) * (1 - fx) + texel(i + 1, j + 1) * fx;
    return glm::vec3(top * (1 - fy) + bottom * fy);
}

// Whether st lies within `margin` texels of an edge between texels of t's level 0: there a NEAREST lookup on
// the GPU may pick either neighbour within float rounding, so tests pass such points over.
inline bool near_texel_edge(const Texture& t, glm::vec2 st, float margin)
{
    const glm::vec2 texel = st * glm::vec2(float(t.width), float(t.height));
    return std::abs(texel.x - std::round(texel.x)) < margin || std::abs(texel.y - std::round(texel.y)) < margin;
}

} // namespace rs::test
