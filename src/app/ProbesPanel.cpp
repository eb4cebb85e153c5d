#include "ProbesPanel.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include <imgui.h>

#include "Camera.h"

namespace sph::app {

namespace {

const char* unitOf(ProbeKind k) {
    switch (k) {
    case ProbeKind::Pressure: return "Pa";
    case ProbeKind::Height: return "m";
    case ProbeKind::Force: return "N";
    }
    return "";
}

const ImU32 kMarkerColor[] = {IM_COL32(255, 120, 60, 255), IM_COL32(80, 200, 255, 255), IM_COL32(255, 230, 80, 255)};

}  // namespace

void drawProbesWindow(const ProbeView& v, float w, float h) {
    if (v.probes.empty()) return;
    ImGui::SetNextWindowPos(ImVec2(std::max(416.0f, w - 388.0f), 68), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(380, std::max(200.0f, h * 0.42f - 76)), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowCollapsed(true, ImGuiCond_FirstUseEver);
    if (ImGui::Begin("Probes")) {
        ImGui::Text("%zu probes, %zu samples", v.probes.size(), v.samples);
        if (!v.times.empty())
            ImGui::Text("last %zu samples: t = %.3f .. %.3f s", v.times.size(), v.times.front(), v.times.back());
        ImGui::TextUnformatted(v.file.empty() ? "not written (--probes FILE writes them)" : ("file: " + v.file).c_str());
        std::size_t column = 0;
        for (const ProbeDesc& p : v.probes) {
            const int n = p.kind == ProbeKind::Force ? 3 : 1;
            for (int a = 0; a < n; ++a, ++column) {
                if (column >= v.values.size()) break;
                const auto& s = v.values[column];
                const float last = s.empty() ? 0.0f : s.back();
                const auto [lo, hi] = s.empty() ? std::pair(0.0f, 1.0f) : [&] {
                    const auto mm = std::minmax_element(s.begin(), s.end());
                    return std::pair(*mm.first, *mm.second);
                }();
                char overlay[96];
                std::snprintf(overlay, sizeof overlay, "%.4g %s (%.4g .. %.4g)", last, unitOf(p.kind), lo, hi);
                ImGui::TextUnformatted(v.columns[column].c_str());
                ImGui::PlotLines(("##probe" + v.columns[column]).c_str(), s.data(), static_cast<int>(s.size()), 0,
                                 overlay, lo, hi > lo ? hi : lo + 1.0f, ImVec2(-1, 48));
            }
        }
    }
    ImGui::End();
}

void drawProbeMarkers(ImDrawList* list, const SimFrame& frame, const render::Camera& camera, float width,
                      float height) {
    const ProbeView& v = frame.status.probes;
    if (v.probes.empty() || width <= 0 || height <= 0) return;
    const glm::mat4 vp = camera.projection(width / height) * camera.view();
    auto project = [&](const glm::vec3& x) -> std::optional<ImVec2> {
        const glm::vec4 c = vp * glm::vec4(x, 1.0f);
        if (c.w <= 1e-6f) return std::nullopt;  // behind the camera
        return ImVec2((c.x / c.w * 0.5f + 0.5f) * width, (0.5f - c.y / c.w * 0.5f) * height);
    };
    std::size_t column = 0;
    for (const ProbeDesc& p : v.probes) {
        const ImU32 color = kMarkerColor[static_cast<int>(p.kind)];
        const float last = column < v.values.size() && !v.values[column].empty() ? v.values[column].back() : 0.0f;
        std::optional<ImVec2> at;
        switch (p.kind) {
        case ProbeKind::Pressure:
            if ((at = project(p.point))) list->AddCircleFilled(*at, 4.0f, color);
            break;
        case ProbeKind::Height: {
            const auto base = project(glm::vec3(p.point.x, 0.0f, p.point.z));
            if ((at = project(glm::vec3(p.point.x, last, p.point.z))) && base) {
                list->AddLine(*base, *at, color, 2.0f);
                list->AddCircleFilled(*at, 3.5f, color);
            }
            break;
        }
        case ProbeKind::Force:
            if (p.obstacle >= 0 && p.obstacle < static_cast<int>(frame.snapshot.obstacles.size()))
                if ((at = project(frame.snapshot.obstacles[p.obstacle].center)))
                    list->AddRect(ImVec2(at->x - 4, at->y - 4), ImVec2(at->x + 4, at->y + 4), color, 0.0f, 0, 2.0f);
            break;
        }
        if (at) list->AddText(ImVec2(at->x + 6, at->y - 7), color, p.name.c_str());
        column += p.kind == ProbeKind::Force ? 3 : 1;
    }
}

}  // namespace sph::app
