// The colour legend: a vertical bar of the colour map with the range's ends and the field's
// name, or swatches when colouring by kind. It is drawn with an ImDrawList, so the same code
// serves the window (inside the GUI frame) and headless images (through ImGuiRenderer).
#pragma once

#include <string>

#include "Scene.h"

struct ImDrawList;

namespace sph::render {

struct LegendInfo {
    std::string title;  // e.g. Snapshot::scalarName
    float min = 0.0f, max = 1.0f;
    ColorBy colorBy = ColorBy::Speed;
};

// Adds the legend at the right edge of a display displayWidth x displayHeight pixels.
void drawLegend(ImDrawList* drawList, float displayWidth, float displayHeight, const LegendInfo& info);

}  // namespace sph::render
