#include "render/render_defaults.h"

#include <algorithm>
#include <cmath>

namespace rs {

glm::uvec2 image_size(std::optional<std::uint32_t> width, std::optional<std::uint32_t> height, const Camera& camera)
{
    float aspect = camera.aspect.value_or(1.0f);
    std::uint32_t w = width.value_or(0), h = height.value_or(0);
    if (!w && !h)
        w = 512;
    if (!w)
        w = std::max<std::uint32_t>(1, std::uint32_t(std::lround(float(h) * aspect)));
    if (!h)
        h = std::max<std::uint32_t>(1, std::uint32_t(std::lround(float(w) / aspect)));
    return {w, h};
}

LightSources light_sources(const std::string& integrator)
{
    return integrator == "path" ? LightSources::punctual_and_emitters : LightSources::punctual_only;
}

} // namespace rs
