// Display encoding of linear radiance for 8-bit output: exposure, a tone curve, then the sRGB transfer
// function (IEC 61966-2-1). EXR output skips all of it and keeps linear radiance.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

#include <glm/glm.hpp>

namespace rs {

enum class ToneCurve {
    clamp,    // none: values above 1 clip
    reinhard, // x / (1 + x) (Reinhard et al., "Photographic Tone Reproduction", 2002)
    aces,     // Narkowicz's fit of the ACES filmic curve (2015)
};

std::optional<ToneCurve> parse_tone_curve(std::string_view name);

struct ToneMapping {
    float exposure_stops = 0.0f; // radiance is multiplied by 2^exposure_stops
    ToneCurve curve = ToneCurve::clamp;
};

float srgb_encode(float linear); // [0, 1] -> [0, 1]
float srgb_decode(float encoded);
// Linear radiance to display sRGB bytes.
glm::u8vec3 tonemap_pixel(glm::vec3 radiance, const ToneMapping& mapping);

} // namespace rs
