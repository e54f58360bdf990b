// A linear-radiance RGB image, row 0 at the top.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace rs {

struct Image {
    std::uint32_t width = 0;
    std::uint32_t height = 0;
    std::vector<glm::vec3> pixels; // width * height, row-major

    Image() = default;
    Image(std::uint32_t w, std::uint32_t h) : width(w), height(h), pixels(std::size_t(w) * h, glm::vec3(0.0f)) {}
    glm::vec3& at(std::uint32_t x, std::uint32_t y) { return pixels[std::size_t(y) * width + x]; }
    const glm::vec3& at(std::uint32_t x, std::uint32_t y) const { return pixels[std::size_t(y) * width + x]; }
};

} // namespace rs
