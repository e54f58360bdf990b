#include "support/image_compare.h"

#include <algorithm>
#include <cmath>

namespace rs::test {

PixelComparison compare_pixels(const Image& image, const Image& reference, double relative, double absolute)
{
    PixelComparison c;
    std::size_t outliers = 0;
    for (std::size_t i = 0; i < image.pixels.size(); ++i) {
        bool bad = false;
        for (int k = 0; k < 3; ++k) {
            double a = image.pixels[i][k], b = reference.pixels[i][k];
            double d = std::abs(a - b);
            c.mean_abs_difference += d;
            c.mean_value += b;
            c.max_value = std::max(c.max_value, b);
            bad = bad || !(d <= relative * std::abs(b) + absolute);
        }
        outliers += bad;
    }
    double n = double(image.pixels.size());
    c.outlier_fraction = double(outliers) / n;
    c.mean_abs_difference /= 3.0 * n;
    c.mean_value /= 3.0 * n;
    return c;
}

} // namespace rs::test
