// Pixel-by-pixel agreement of a GPU image with a CPU reference, for the GPU-against-CPU tests.
#pragma once

#include "image/image.h"

namespace rs::test {

struct PixelComparison {
    double outlier_fraction = 0.0;    // pixels with a channel outside |a - b| <= relative |b| + absolute
    double mean_abs_difference = 0.0; // over pixels and channels
    double mean_value = 0.0;          // of the reference
    double max_value = 0.0;           // of the reference
};

PixelComparison compare_pixels(const Image& image, const Image& reference, double relative, double absolute);

} // namespace rs::test
