// Error metrics between a rendered image and a reference, as shared/scenes/README.md defines them, and
// the box downsampling that compares a k-times-larger render (or a smaller one against a reference
// averaged down).
#pragma once

#include <cstdint>

#include "image/image.h"

namespace rs {

struct ImageMetrics {
    double rmse = 0.0;      // sqrt(sum (a - b)^2 / N)
    double relmse = 0.0;    // sum ((a - b)^2 / (b^2 + 0.01)) / N
    double mae = 0.0;       // sum |a - b| / N
    double lum_ratio = 0.0; // mean Y(a) / mean Y(b), Y = 0.2126 R + 0.7152 G + 0.0722 B
    std::uint64_t nonfinite = 0; // values of a that are NaN or infinite (excluded from the sums)
};

// a: the candidate, b: the reference, of the same size; N = 3 x pixels. Throws std::invalid_argument when
// the sizes differ.
ImageMetrics compare_images(const Image& a, const Image& b);

// The mean over k x k blocks; width and height must be multiples of k.
Image box_downsample(const Image& image, std::uint32_t k);

// Rec. 709 luminance of linear RGB.
inline double luminance(glm::vec3 c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }

} // namespace rs
