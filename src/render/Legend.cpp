#include "Legend.h"

#include <algorithm>
#include <cstdio>

#include <imgui.h>

#include "ColorMap.h"

namespace sph::render {

namespace {

ImU32 toImColor(const glm::vec3& c, float alpha = 1.0f) { return ImGui::ColorConvertFloat4ToU32({c.r, c.g, c.b, alpha}); }

std::string formatValue(float v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.3g", static_cast<double>(v));
    return text;
}

}  // namespace

LegendInfo legendFor(const Snapshot& snapshot, const RenderOptions& options) {
    LegendInfo info;
    info.colorBy = options.colorBy;
    info.title = snapshot.scalarName.empty() ? colorMode(options.colorBy).title : snapshot.scalarName;
    info.min = snapshot.scalarMin;
    info.max = snapshot.scalarMax;
    if (options.colorBy != ColorBy::Kind) info.note = snapshot.scalarAutomatic ? "auto: 2-98 % of fluid" : "fixed range";
    return info;
}

void drawLegend(ImDrawList* list, float left, float top, float right, float bottom, const LegendInfo& info) {
    const float displayHeight = bottom - top;
    const float margin = 16.0f, pad = 6.0f, barWidth = 18.0f;
    const float lineHeight = ImGui::GetFontSize();
    const ImU32 text = IM_COL32(235, 235, 235, 255);
    const ImU32 panel = IM_COL32(0, 0, 0, 140);  // keeps the text readable on any background

    if (info.colorBy == ColorBy::Kind) {
        const char* names[2] = {"fluid", "obstacle"};
        float width = 0.0f;
        for (const char* n : names) width = std::max(width, ImGui::CalcTextSize(n).x);
        const float boxW = lineHeight + pad + width + 2 * pad;
        const ImVec2 p0(std::max(left, right - margin - boxW), top + margin);
        list->AddRectFilled(p0, {p0.x + boxW, p0.y + 2 * (lineHeight + pad) + pad}, panel, 4.0f);
        for (int k = 0; k < 2; ++k) {
            const ImVec2 swatch(p0.x + pad, p0.y + pad + k * (lineHeight + pad));
            list->AddRectFilled(swatch, {swatch.x + lineHeight, swatch.y + lineHeight},
                                toImColor(colormap::kindColor(static_cast<std::uint8_t>(k))));
            list->AddText({swatch.x + lineHeight + pad, swatch.y}, text, names[k]);
        }
        return;
    }

    const std::string maxText = formatValue(info.max), minText = formatValue(info.min);
    const float labelW = std::max(ImGui::CalcTextSize(maxText.c_str()).x, ImGui::CalcTextSize(minText.c_str()).x);
    const float titleW = std::max(ImGui::CalcTextSize(info.title.c_str()).x, ImGui::CalcTextSize(info.note.c_str()).x);
    const float noteH = info.note.empty() ? 0.0f : lineHeight;
    const float barHeight = std::clamp(displayHeight * 0.4f, 40.0f, 400.0f);
    const float boxW = std::max(barWidth + pad + labelW, titleW) + 2 * pad;
    const float boxH = lineHeight + noteH + 2 * pad + barHeight + 2 * pad;
    const ImVec2 p0(std::max(left, right - margin - boxW), top + margin);
    list->AddRectFilled(p0, {p0.x + boxW, p0.y + boxH}, panel, 4.0f);
    list->AddText({p0.x + pad, p0.y + pad}, text, info.title.c_str());
    if (!info.note.empty()) list->AddText({p0.x + pad, p0.y + pad + lineHeight}, IM_COL32(190, 190, 195, 255), info.note.c_str());

    // The bar in short vertical gradients between colour-map samples, maximum at the top.
    const ImVec2 bar(p0.x + pad, p0.y + lineHeight + noteH + 2 * pad + pad * 0.5f);
    const int segments = 32;
    for (int i = 0; i < segments; ++i) {
        const float t0 = 1.0f - static_cast<float>(i) / segments, t1 = 1.0f - static_cast<float>(i + 1) / segments;
        const ImU32 top = toImColor(colormap::viridis(t0)), bottom = toImColor(colormap::viridis(t1));
        const float y0 = bar.y + barHeight * i / segments, y1 = bar.y + barHeight * (i + 1) / segments;
        list->AddRectFilledMultiColor({bar.x, y0}, {bar.x + barWidth, y1}, top, top, bottom, bottom);
    }
    list->AddRect(bar, {bar.x + barWidth, bar.y + barHeight}, IM_COL32(235, 235, 235, 160));
    const float labelX = bar.x + barWidth + pad;
    list->AddText({labelX, bar.y}, text, maxText.c_str());
    list->AddText({labelX, bar.y + barHeight - lineHeight}, text, minText.c_str());
}

}  // namespace sph::render
