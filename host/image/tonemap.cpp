#include "image/tonemap.h"

#include <cmath>

#include "shared/tone_curves.h"

namespace rs {

static_assert(std::uint32_t(ToneCurve::clamp) == gpu::RS_TONE_CLAMP && std::uint32_t(ToneCurve::reinhard) == gpu::RS_TONE_REINHARD &&
              std::uint32_t(ToneCurve::aces) == gpu::RS_TONE_ACES);

std::optional<ToneCurve> parse_tone_curve(std::string_view name)
{
    if (name == "none" || name == "clamp")
        return ToneCurve::clamp;
    if (name == "reinhard")
        return ToneCurve::reinhard;
    if (name == "aces")
        return ToneCurve::aces;
    return std::nullopt;
}

float srgb_encode(float c) { return gpu::srgb_encode(c); }

float srgb_decode(float c)
{
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

glm::u8vec3 tonemap_pixel(glm::vec3 radiance, const ToneMapping& mapping)
{
    float scale = std::exp2(mapping.exposure_stops);
    glm::u8vec3 out;
    for (int c = 0; c < 3; ++c)
        out[c] = static_cast<std::uint8_t>(std::lround(255.0f * gpu::srgb_encode(gpu::tone_curve(radiance[c] * scale, std::uint32_t(mapping.curve)))));
    return out;
}

} // namespace rs
