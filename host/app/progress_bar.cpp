#include "app/progress_bar.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace rs::app {

namespace {

std::string format_duration(double seconds)
{
    char text[32];
    if (!std::isfinite(seconds) || seconds < 0.0)
        return "?";
    if (seconds < 60.0)
        std::snprintf(text, sizeof(text), "%.0f s", std::ceil(seconds));
    else if (seconds < 3600.0)
        std::snprintf(text, sizeof(text), "%d min %02d s", int(seconds) / 60, int(seconds) % 60);
    else
        std::snprintf(text, sizeof(text), "%d h %02d min", int(seconds) / 3600, int(seconds) / 60 % 60);
    return text;
}

void draw_bar(std::uint32_t done, std::uint32_t target, double fraction, double eta, double mrays)
{
    constexpr int width = 30;
    int filled = std::clamp(int(std::lround(fraction * width)), 0, width);
    std::string bar(std::size_t(filled), '#');
    bar.append(std::size_t(width - filled), '.');
    std::fprintf(stderr, "\rraystack: [%s] %u/%u spp, ETA %s, %.2f Mrays/s   ", bar.c_str(), done, target,
                 format_duration(eta).c_str(), mrays);
    std::fflush(stderr);
}

} // namespace

ProgressiveResult render_progressively(Renderer& renderer, std::uint32_t spp, std::optional<double> time_limit_seconds,
                                       std::chrono::steady_clock::time_point start, bool show_bar)
{
    using clock = std::chrono::steady_clock;
    auto seconds_since = [](clock::time_point t) { return std::chrono::duration<double>(clock::now() - t).count(); };
    const auto render_start = clock::now();
    ProgressiveResult result;
    std::uint32_t chunk = 1;
    // Chunks of about this long keep the bar and the time limit responsive without many tiny submissions.
    constexpr double chunk_seconds = 0.5;
    while (result.spp < spp) {
        std::uint32_t n = std::min(chunk, spp - result.spp);
        const auto chunk_start = clock::now();
        renderer.add_samples(n);
        result.spp += n;
        double chunk_time = std::max(seconds_since(chunk_start), 1e-6);
        double per_spp = seconds_since(render_start) / result.spp;
        double remaining = (spp - result.spp) * per_spp;
        double left = time_limit_seconds ? *time_limit_seconds - seconds_since(start) : remaining;
        if (show_bar) {
            double elapsed = seconds_since(render_start);
            double mrays = elapsed > 0.0 ? double(renderer.counts().rays) / elapsed * 1e-6 : 0.0;
            double eta = std::min(remaining, std::max(left, 0.0));
            double fraction = time_limit_seconds ? std::max(double(result.spp) / spp, 1.0 - eta / (eta + elapsed))
                                                 : double(result.spp) / spp;
            draw_bar(result.spp, spp, fraction, eta, mrays);
        }
        if (result.spp < spp && time_limit_seconds && left <= 0.0) {
            result.stopped_by_time = true;
            break;
        }
        double next = chunk_seconds / (chunk_time / n);
        if (time_limit_seconds)
            next = std::min(next, left / per_spp); // do not run far past the limit
        chunk = std::uint32_t(std::clamp(next, 1.0, 65536.0));
    }
    if (show_bar)
        std::fprintf(stderr, "\r%*s\r", 90, "");
    return result;
}

} // namespace rs::app
