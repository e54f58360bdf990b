#include "image/image_metrics.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rs {

ImageMetrics compare_images(const Image& a, const Image& b)
{
    if (a.width != b.width || a.height != b.height)
        throw std::invalid_argument("cannot compare a " + std::to_string(a.width) + "x" + std::to_string(a.height) +
                                    " image with a " + std::to_string(b.width) + "x" + std::to_string(b.height) + " one");
    ImageMetrics m;
    double se = 0.0, rel = 0.0, ae = 0.0, ya = 0.0, yb = 0.0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) {
        for (int c = 0; c < 3; ++c) {
            double x = a.pixels[i][c], r = b.pixels[i][c];
            if (!std::isfinite(x)) {
                ++m.nonfinite;
                continue;
            }
            double d = x - r;
            se += d * d;
            rel += d * d / (r * r + 0.01);
            ae += std::abs(d);
        }
        ya += luminance(a.pixels[i]);
        yb += luminance(b.pixels[i]);
    }
    double n = 3.0 * double(a.pixels.size());
    m.rmse = std::sqrt(se / n);
    m.relmse = rel / n;
    m.mae = ae / n;
    m.lum_ratio = yb > 0.0 ? ya / yb : 0.0;
    return m;
}

Image box_downsample(const Image& image, std::uint32_t k)
{
    if (k == 0 || image.width % k != 0 || image.height % k != 0)
        throw std::invalid_argument("cannot box-average a " + std::to_string(image.width) + "x" +
                                    std::to_string(image.height) + " image over " + std::to_string(k) + "x" +
                                    std::to_string(k) + " blocks");
    Image out(image.width / k, image.height / k);
    for (std::uint32_t y = 0; y < out.height; ++y)
        for (std::uint32_t x = 0; x < out.width; ++x) {
            glm::dvec3 sum(0.0);
            for (std::uint32_t j = 0; j < k; ++j)
                for (std::uint32_t i = 0; i < k; ++i)
                    sum += glm::dvec3(image.at(x * k + i, y * k + j));
            out.at(x, y) = glm::vec3(sum / double(k * k));
        }
    return out;
}

} // namespace rs
