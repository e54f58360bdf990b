#include "packed/environment_map.h"

#include <cmath>

#include "image/image_io.h"

namespace rs {

EnvironmentMap pack_environment_map(const Image& image)
{
    EnvironmentMap map;
    if (image.width == 0 || image.height == 0)
        return map;
    const std::uint32_t w = image.width, h = image.height;
    map.width = w;
    map.height = h;
    map.table.assign(std::size_t(w) * h + h, glm::vec4(0.0f));
    const double pi = 3.14159265358979323846;

    // Row weights and conditional CDFs in double precision, stored as floats.
    std::vector<double> row_weight(h, 0.0);
    std::vector<double> weights(w);
    double total = 0.0;
    for (std::uint32_t y = 0; y < h; ++y) {
        double sin_theta = std::sin(pi * (y + 0.5) / h);
        double sum = 0.0;
        for (std::uint32_t x = 0; x < w; ++x) {
            glm::vec3 c = glm::max(image.at(x, y), glm::vec3(0.0f));
            if (!std::isfinite(c.r) || !std::isfinite(c.g) || !std::isfinite(c.b))
                c = glm::vec3(0.0f);
            double luminance = 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
            weights[x] = luminance * sin_theta;
            sum += weights[x];
            map.table[std::size_t(y) * w + x] = glm::vec4(c, 0.0f);
        }
        double running = 0.0;
        for (std::uint32_t x = 0; x < w; ++x) {
            running += sum > 0.0 ? weights[x] : 1.0;
            double cdf = x + 1 == w ? 1.0 : running / (sum > 0.0 ? sum : double(w));
            map.table[std::size_t(y) * w + x].w = float(cdf);
        }
        row_weight[y] = sum;
        total += sum;
    }
    double running = 0.0;
    for (std::uint32_t y = 0; y < h; ++y) {
        // A black image is sampled uniformly per texel: rows by their sin(theta) share of the sphere.
        double weight = total > 0.0 ? row_weight[y] : std::sin(pi * (y + 0.5) / h);
        running += weight;
        row_weight[y] = weight;
    }
    double sum_rows = running;
    running = 0.0;
    for (std::uint32_t y = 0; y < h; ++y) {
        running += row_weight[y];
        glm::vec4& row = map.table[std::size_t(w) * h + y];
        row.x = y + 1 == h ? 1.0f : float(running / sum_rows);
        row.y = float(row_weight[y] / sum_rows);
    }
    return map;
}

EnvironmentMap load_environment_map(const std::filesystem::path& path)
{
    Image image = read_image(path);
    if (image.width < 2 || image.height < 1)
        throw ImageError(path.string() + ": an environment map needs at least 2 x 1 texels");
    return pack_environment_map(image);
}

double environment_texel_probability(const EnvironmentMap& map, std::uint32_t x, std::uint32_t y)
{
    const std::size_t w = map.width;
    double below = x > 0 ? map.table[y * w + x - 1].w : 0.0;
    return double(map.table[w * map.height + y].y) * (double(map.table[y * w + x].w) - below);
}

} // namespace rs
