#include "view/control_panel.h"

#include <algorithm>
#include <vector>

#include <imgui.h>

#include "render/integrators.h"

namespace rs {

PanelActions draw_control_panel(ViewSettings& settings, const PanelStats& stats)
{
    PanelActions actions;
    ImGui::SetNextWindowPos(ImVec2(8.0f, 8.0f), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowBgAlpha(0.75f);
    if (!ImGui::Begin("raystack", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
        ImGui::End();
        return actions;
    }
    ImGui::TextUnformatted(stats.device.c_str());
    if (stats.max_spp)
        ImGui::Text("%u / %u spp", stats.spp, stats.max_spp);
    else
        ImGui::Text("%u spp", stats.spp);
    ImGui::Text("%.1f ms/frame   %.2f Mrays/s", stats.ms_per_frame, stats.mrays_per_second);
    if (stats.preview_scale > 1)
        ImGui::Text("%ux%u (moving: 1/%u)", stats.render_size.x, stats.render_size.y, stats.preview_scale);
    else
        ImGui::Text("%ux%u", stats.render_size.x, stats.render_size.y);
    ImGui::Separator();

    const auto& list = integrators();
    int current = 0;
    for (std::size_t i = 0; i < list.size(); ++i)
        if (list[i].name == settings.integrator)
            current = int(i);
    auto name_of = [](void* data, int i, const char** out) {
        *out = (*static_cast<const std::vector<IntegratorInfo>*>(data))[std::size_t(i)].name.c_str();
        return true;
    };
    if (ImGui::Combo("integrator", &current, name_of, const_cast<void*>(static_cast<const void*>(&list)), int(list.size())))
        settings.integrator = list[std::size_t(current)].name;
    int depth = int(settings.max_depth);
    if (ImGui::SliderInt("max depth", &depth, 0, 16))
        settings.max_depth = std::uint32_t(depth);
    int spf = int(settings.samples_per_frame);
    if (ImGui::SliderInt("samples/frame", &spf, 1, 64))
        settings.samples_per_frame = std::uint32_t(std::max(spf, 1));
    ImGui::SliderFloat("exposure", &settings.mapping.exposure_stops, -10.0f, 10.0f, "%.1f stops");
    int curve = int(settings.mapping.curve);
    if (ImGui::Combo("tone curve", &curve, "none\0reinhard\0aces\0\0"))
        settings.mapping.curve = ToneCurve(curve);
    ImGui::DragFloat("aperture", &settings.aperture_radius, 0.001f, 0.0f, 10.0f, "%.3f m");
    ImGui::DragFloat("focus", &settings.focus_distance, 0.01f, 0.001f, 1000.0f, "%.3f m");
    settings.aperture_radius = std::max(settings.aperture_radius, 0.0f);
    settings.focus_distance = std::max(settings.focus_distance, 0.001f);
    ImGui::Checkbox("vsync", &settings.vsync);
    ImGui::Separator();
    actions.screenshot = ImGui::Button("screenshot (P)");
    ImGui::SameLine();
    actions.print_camera = ImGui::Button("print camera (C)");
    actions.frame_scene = ImGui::Button("frame scene (F)");
    ImGui::SameLine();
    actions.file_camera = ImGui::Button("file camera (Home)");
    if (ImGui::CollapsingHeader("controls")) {
        ImGui::TextUnformatted("left drag: orbit    middle / shift+left drag: pan\n"
                               "wheel: dolly        right drag: look around\n"
                               "W/S A/D Q/E: fly (shift: faster)\n"
                               "Tab: hide this panel    Esc: quit");
    }
    ImGui::End();
    return actions;
}

} // namespace rs
