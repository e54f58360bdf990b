// raystack compare: the error metrics of shared/scenes/README.md between a render and a reference image.
#include <cstdio>
#include <iostream>

#include "app/commands.h"
#include "image/image_io.h"
#include "image/image_metrics.h"

namespace rs::app {

namespace {

struct CompareOptions {
    std::string candidate;
    std::string reference;
    std::string difference; // optional output: |a - b| per pixel and channel
    float difference_scale = 1.0f;
};

int run_compare(const CompareOptions& o)
{
    try {
        Image a = read_image(o.candidate);
        Image b = read_image(o.reference);
        // A k-times-larger candidate is box-averaged to the reference's size; a k-times-smaller one is
        // compared with the reference box-averaged down.
        if (a.width > b.width && b.width > 0 && a.width % b.width == 0 && a.height == b.height * (a.width / b.width))
            a = box_downsample(a, a.width / b.width);
        else if (b.width > a.width && a.width > 0 && b.width % a.width == 0 && b.height == a.height * (b.width / a.width))
            b = box_downsample(b, b.width / a.width);
        ImageMetrics m = compare_images(a, b);
        if (!o.difference.empty()) {
            Image d(a.width, a.height);
            for (std::size_t i = 0; i < d.pixels.size(); ++i)
                d.pixels[i] = glm::abs(a.pixels[i] - b.pixels[i]) * o.difference_scale;
            write_image(o.difference, d);
        }
        std::printf("rmse %.6g relmse %.6g mae %.6g lum_ratio %.6f nonfinite %llu\n", m.rmse, m.relmse, m.mae,
                    m.lum_ratio, static_cast<unsigned long long>(m.nonfinite));
        return m.nonfinite ? 1 : 0;
    } catch (const std::exception& e) {
        std::cerr << "raystack: error: " << e.what() << "\n";
        return 1;
    }
}

} // namespace

Command add_compare_command(CLI::App& app)
{
    auto o = std::make_shared<CompareOptions>();
    CLI::App* sub = app.add_subcommand(
        "compare", "Error of an image against a reference (RMSE, relMSE, MAE, luminance ratio; ../shared/scenes/README.md)");
    sub->add_option("candidate", o->candidate, "Rendered image (.exr, .hdr or .png)")->required();
    sub->add_option("reference", o->reference, "Reference image; sizes may differ by an integer factor")->required();
    sub->add_option("--difference", o->difference, "Write |candidate - reference| to this image (.exr or .png)");
    sub->add_option("--difference-scale", o->difference_scale, "Multiply the difference image by this")
        ->check(CLI::PositiveNumber);
    return {sub, [o]() { return run_compare(*o); }};
}

} // namespace rs::app
