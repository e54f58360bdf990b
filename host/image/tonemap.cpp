#include "image/tonemap.h"

#include <cmath>

namespace rs {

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

float srgb_encode(float c)
{
    c = glm::clamp(c, 0.0f, 1.0f);
    return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

float srgb_decode(float c)
{
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

static float tone(float x, ToneCurve curve)
{
    if (!(x > 0.0f)) // negative and NaN show as black
        return 0.0f;
    switch (curve) {
    case ToneCurve::clamp: return std::min(x, 1.0f);
    case ToneCurve::reinhard: return x / (1.0f + x);
    case ToneCurve::aces: return glm::clamp((x * (2.51f * x + 0.03f)) / (x * (2.43f * x + 0.59f) + 0.14f), 0.0f, 1.0f);
    }
    return x;
}

glm::u8vec3 tonemap_pixel(glm::vec3 radiance, const ToneMapping& mapping)
{
    float scale = std::exp2(mapping.exposure_stops);
    glm::u8vec3 out;
    for (int c = 0; c < 3; ++c)
        out[c] = static_cast<std::uint8_t>(std::lround(255.0f * srgb_encode(tone(radiance[c] * scale, mapping.curve))));
    return out;
}

} // namespace rs
