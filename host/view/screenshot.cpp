#include "view/screenshot.h"

#include "image/image_io.h"

namespace rs {

ScreenshotPaths screenshot_paths(const std::filesystem::path& dir, const std::filesystem::path& scene,
                                 const std::string& integrator, std::uint32_t spp)
{
    std::string base = scene.stem().string() + "-" + integrator + "-" + std::to_string(spp) + "spp";
    for (int n = 1;; ++n) {
        std::string name = n == 1 ? base : base + "-" + std::to_string(n);
        ScreenshotPaths p{dir / (name + ".png"), dir / (name + ".exr")};
        if (!std::filesystem::exists(p.png) && !std::filesystem::exists(p.exr))
            return p;
    }
}

ScreenshotPaths save_screenshot(const std::filesystem::path& dir, const std::filesystem::path& scene,
                                const std::string& integrator, std::uint32_t spp, const Image& mean,
                                const ToneMapping& mapping)
{
    ScreenshotPaths p = screenshot_paths(dir, scene, integrator, spp);
    write_image(p.png, mean, mapping);
    write_image(p.exr, mean, mapping);
    return p;
}

} // namespace rs
