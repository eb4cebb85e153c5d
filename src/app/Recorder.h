// Frame recording of the window's view: a video through ffmpeg when it is on PATH (raw RGBA
// frames piped to it), else numbered PNG files in a new folder.
//
// Frames come from the render thread, one per newly displayed simulation frame. When the
// display skipped simulation frames (it only shows the newest), the picture is held for them,
// so the recording runs at the scene's fps with the simulation's timing.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace sph::app {

// A file under dir named stem_NNNN.ext (or stem_NNNN/ for an empty ext) that does not exist yet.
std::filesystem::path nextFreePath(const std::filesystem::path& dir, const std::string& stem, const std::string& ext);

// Whether an executable named ffmpeg is in one of PATH's folders.
bool ffmpegOnPath();

class Recorder {
public:
    Recorder() = default;
    ~Recorder();
    Recorder(const Recorder&) = delete;
    Recorder& operator=(const Recorder&) = delete;

    // Starts recording width x height frames (both even, as video encoders want) under outDir,
    // at fps frames per second. Returns the video file or the folder. Throws std::runtime_error.
    std::filesystem::path start(const std::filesystem::path& outDir, int width, int height, double fps,
                                bool allowVideo = true);
    // Adds the image of output frame `frame` (rows bottom-up, as glReadPixels returns them).
    void add(int frame, const std::vector<std::uint8_t>& bottomUpRgba);
    // Finishes the file(s); returns how many frames were written.
    int stop();

    bool active() const { return active_; }
    bool video() const { return pipe_ != nullptr; }
    const std::filesystem::path& target() const { return target_; }
    int frames() const { return written_; }
    int width() const { return width_; }
    int height() const { return height_; }

private:
    void write(const std::vector<std::uint8_t>& bottomUpRgba);

    bool active_ = false;
    std::FILE* pipe_ = nullptr;
    std::filesystem::path target_, lastPng_;
    int width_ = 0, height_ = 0;
    int lastFrame_ = -1;
    int written_ = 0;
    std::vector<std::uint8_t> flipped_;
};

}  // namespace sph::app
