#include "packed/mip_chain.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "shared/texture_layout.h"

namespace rs {
namespace {

// The overlap of destination texel i of n with each source texel of m on one axis, as (first, weights).
struct AxisWeights {
    std::uint32_t first = 0;
    std::vector<double> weights; // sum to 1
};

std::vector<AxisWeights> box_weights(std::uint32_t m, std::uint32_t n)
{
    std::vector<AxisWeights> out(n);
    const double scale = double(m) / double(n);
    for (std::uint32_t i = 0; i < n; ++i) {
        const double a = i * scale, b = (i + 1) * scale;
        AxisWeights& w = out[i];
        w.first = std::uint32_t(std::floor(a));
        for (std::uint32_t j = w.first; j < m && double(j) < b; ++j)
            w.weights.push_back((std::min(b, double(j + 1)) - std::max(a, double(j))) / scale);
    }
    return out;
}

} // namespace

std::uint32_t mip_level_count(std::uint32_t width, std::uint32_t height)
{
    std::uint32_t levels = 1;
    for (std::uint32_t size = std::max(width, height); size > 1 && levels < gpu::RS_TEXTURE_MAX_LEVELS; size >>= 1)
        ++levels;
    return levels;
}

std::vector<std::uint32_t> build_mip_chain(const Texture& texture)
{
    std::uint32_t w = texture.width, h = texture.height;
    const std::size_t n0 = std::size_t(w) * h;
    std::vector<std::uint32_t> out(n0);
    // Little-endian hosts: the bytes R, G, B, A become one uint with R in the low byte, as unpackUnorm4x8
    // reads it.
    std::memcpy(out.data(), texture.rgba.data(), 4 * n0);
    std::vector<double> level(texture.rgba.begin(), texture.rgba.end()); // the previous level, unrounded
    const std::uint32_t levels = mip_level_count(w, h);
    for (std::uint32_t k = 1; k < levels; ++k) {
        const std::uint32_t nw = std::max(w >> 1, 1u), nh = std::max(h >> 1, 1u);
        const std::vector<AxisWeights> wx = box_weights(w, nw), wy = box_weights(h, nh);
        std::vector<double> next(4 * std::size_t(nw) * nh, 0.0);
        for (std::uint32_t y = 0; y < nh; ++y)
            for (std::uint32_t x = 0; x < nw; ++x) {
                double* d = &next[4 * (std::size_t(y) * nw + x)];
                for (std::size_t j = 0; j < wy[y].weights.size(); ++j)
                    for (std::size_t i = 0; i < wx[x].weights.size(); ++i) {
                        const double weight = wy[y].weights[j] * wx[x].weights[i];
                        const double* s = &level[4 * (std::size_t(wy[y].first + j) * w + wx[x].first + i)];
                        for (int c = 0; c < 4; ++c)
                            d[c] += weight * s[c];
                    }
            }
        for (std::size_t t = 0; t < std::size_t(nw) * nh; ++t) {
            std::uint32_t texel = 0;
            for (int c = 0; c < 4; ++c)
                texel |= std::uint32_t(std::clamp(std::lround(next[4 * t + c]), 0l, 255l)) << (8 * c);
            out.push_back(texel);
        }
        level = std::move(next);
        w = nw;
        h = nh;
    }
    return out;
}

} // namespace rs
