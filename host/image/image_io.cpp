#include "image/image_io.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <random>
#include <system_error>

#include <tinyexr.h>

#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb_image_write.h>
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#define STBI_ONLY_HDR
#include <stb_image.h>

namespace rs {

namespace {

std::string lower_extension(const std::filesystem::path& path)
{
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

std::filesystem::path temporary_beside(const std::filesystem::path& path)
{
    std::random_device rd;
    std::filesystem::path tmp = path;
    tmp += ".tmp-" + std::to_string(rd() % 1000000);
    return tmp;
}

void write_png(const std::filesystem::path& path, const Image& image, const ToneMapping& mapping)
{
    std::vector<std::uint8_t> bytes(std::size_t(image.width) * image.height * 3);
    for (std::size_t i = 0; i < image.pixels.size(); ++i) {
        glm::u8vec3 c = tonemap_pixel(image.pixels[i], mapping);
        bytes[3 * i + 0] = c.r;
        bytes[3 * i + 1] = c.g;
        bytes[3 * i + 2] = c.b;
    }
    if (!stbi_write_png(path.c_str(), int(image.width), int(image.height), 3, bytes.data(), int(image.width) * 3))
        throw ImageError(path.string() + ": cannot write PNG");
}

void write_exr(const std::filesystem::path& path, const Image& image)
{
    const char* err = nullptr;
    int r = SaveEXR(&image.pixels[0].x, int(image.width), int(image.height), 3, 0, path.c_str(), &err);
    if (r != TINYEXR_SUCCESS) {
        std::string message = err ? err : "unknown error";
        if (err)
            FreeEXRErrorMessage(err);
        throw ImageError(path.string() + ": cannot write EXR: " + message);
    }
}

} // namespace

ImageFormat image_format_for(const std::filesystem::path& path)
{
    std::string ext = lower_extension(path);
    if (ext == ".png")
        return ImageFormat::png;
    if (ext == ".exr")
        return ImageFormat::exr;
    throw ImageError(path.string() + ": unsupported image format '" + ext + "' (use .png or .exr)");
}

void write_image(const std::filesystem::path& path, const Image& image, const ToneMapping& mapping)
{
    ImageFormat format = image_format_for(path);
    if (image.width == 0 || image.height == 0 || image.pixels.size() != std::size_t(image.width) * image.height)
        throw ImageError(path.string() + ": empty image");
    std::filesystem::path parent = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
    if (!std::filesystem::is_directory(parent))
        throw ImageError(path.string() + ": the folder " + parent.string() + " does not exist");
    std::filesystem::path tmp = temporary_beside(path);
    try {
        if (format == ImageFormat::png)
            write_png(tmp, image, mapping);
        else
            write_exr(tmp, image);
        std::error_code ec;
        std::filesystem::rename(tmp, path, ec);
        if (ec)
            throw ImageError(path.string() + ": cannot write: " + ec.message());
    } catch (...) {
        std::error_code ignored;
        std::filesystem::remove(tmp, ignored);
        throw;
    }
}

Image read_image(const std::filesystem::path& path)
{
    std::string ext = lower_extension(path);
    if (ext == ".exr") {
        float* rgba = nullptr;
        int w = 0, h = 0;
        const char* err = nullptr;
        if (LoadEXR(&rgba, &w, &h, path.c_str(), &err) != TINYEXR_SUCCESS) {
            std::string message = err ? err : "unknown error";
            if (err)
                FreeEXRErrorMessage(err);
            throw ImageError(path.string() + ": cannot read EXR: " + message);
        }
        Image image{std::uint32_t(w), std::uint32_t(h)};
        for (std::size_t i = 0; i < image.pixels.size(); ++i)
            image.pixels[i] = glm::vec3(rgba[4 * i], rgba[4 * i + 1], rgba[4 * i + 2]);
        std::free(rgba);
        return image;
    }
    if (ext == ".png") {
        int w = 0, h = 0, n = 0;
        std::uint8_t* data = stbi_load(path.c_str(), &w, &h, &n, 3);
        if (!data)
            throw ImageError(path.string() + ": cannot read PNG: " + stbi_failure_reason());
        Image image{std::uint32_t(w), std::uint32_t(h)};
        for (std::size_t i = 0; i < image.pixels.size(); ++i)
            for (int c = 0; c < 3; ++c)
                image.pixels[i][c] = srgb_decode(float(data[3 * i + c]) / 255.0f);
        stbi_image_free(data);
        return image;
    }
    if (ext == ".hdr") {
        // Radiance RGBE (Ward, "Real Pixels", Graphics Gems II, 1991): linear values, as EXR.
        int w = 0, h = 0, n = 0;
        float* data = stbi_loadf(path.c_str(), &w, &h, &n, 3);
        if (!data)
            throw ImageError(path.string() + ": cannot read Radiance HDR: " + stbi_failure_reason());
        Image image{std::uint32_t(w), std::uint32_t(h)};
        for (std::size_t i = 0; i < image.pixels.size(); ++i)
            image.pixels[i] = glm::vec3(data[3 * i], data[3 * i + 1], data[3 * i + 2]);
        stbi_image_free(data);
        return image;
    }
    throw ImageError(path.string() + ": unsupported image format '" + ext + "' (use .png, .exr or .hdr)");
}

} // namespace rs
