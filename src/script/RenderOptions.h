// How a scene is drawn: the camera, the colour mode and its ranges, sizes and visibility.
// The scene file's `render` table fills it (SceneBuilder); the renderers read it. The solver
// never does, which is why it lives here, in the scene layer, and not in sph::SceneDesc.
#pragma once

#include <array>
#include <optional>
#include <string_view>

#include <glm/glm.hpp>

namespace sph {

// What the particles' colour shows. The order is that of colorModes().
enum class ColorBy : int { Speed = 0, Density = 1, Pressure = 2, Vorticity = 3, Kind = 4 };

struct ColorMode {
    ColorBy mode;
    const char* name;   // the scene file's and the GUI's name
    const char* title;  // the legend's, with the unit
};

// Every colour mode, in ColorBy order: the one list the scene keys, the C key, the GUI and
// the legend use.
inline constexpr std::array<ColorMode, 5> kColorModes{{
    {ColorBy::Speed, "speed", "speed (m/s)"},
    {ColorBy::Density, "density", "density (kg/m^3)"},
    {ColorBy::Pressure, "pressure", "pressure (Pa)"},
    {ColorBy::Vorticity, "vorticity", "vorticity (1/s)"},
    {ColorBy::Kind, "kind", "kind"},
}};
inline constexpr int kColorModeCount = static_cast<int>(kColorModes.size());

inline const ColorMode& colorMode(ColorBy by) { return kColorModes[static_cast<int>(by)]; }
inline ColorBy nextColorMode(ColorBy by) { return static_cast<ColorBy>((static_cast<int>(by) + 1) % kColorModeCount); }
inline std::optional<ColorBy> colorModeByName(std::string_view name) {
    for (const ColorMode& m : kColorModes)
        if (name == m.name) return m.mode;
    return std::nullopt;
}

// A fixed colour range, or (min == max) automatic: robust percentiles of the fluid's values,
// smoothed over frames.
struct ColorRange {
    float min = 0.0f, max = 0.0f;
    bool automatic() const { return !(max > min); }
};

// points: the paper's sphere-shaded sprites; surface: a screen-space liquid surface.
enum class RenderMode : int { Points = 0, Surface = 1 };

struct CameraDesc {
    glm::vec3 eye{3.0f, 2.0f, 6.0f};
    glm::vec3 target{0.0f};
    glm::vec3 up{0.0f, 1.0f, 0.0f};
    float fovDegrees = 45.0f;
};

struct RenderOptions {
    RenderMode mode = RenderMode::Points;
    CameraDesc camera;
    ColorBy colorBy = ColorBy::Speed;
    std::array<ColorRange, kColorModeCount> ranges{};  // one per colour mode, all automatic by default
    float pointRadius = 0.0f;                           // world units; 0 = half the particle spacing
    int width = 1280, height = 720;
    glm::vec3 background{0.12f, 0.13f, 0.15f};
    bool showObstacles = true;
    bool showPlanes = true;
    bool showProbes = true;  // the scene's probes as markers (Snapshot::probeLines)
    // A bare color_range = {lo, hi} belongs to the mode color_by named when it was written:
    // that mode (-1: the file has none) and what color_ranges said for it (automatic if nothing).
    // A save that changes color_by but not color_range leaves the range with its mode.
    int bareRangeMode = -1;
    ColorRange bareRangeReplaced;

    ColorRange& range(ColorBy by) { return ranges[static_cast<int>(by)]; }
    const ColorRange& range(ColorBy by) const { return ranges[static_cast<int>(by)]; }
    ColorRange& range() { return range(colorBy); }
    const ColorRange& range() const { return range(colorBy); }
};

}  // namespace sph
