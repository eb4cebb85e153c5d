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
    // Starts a video into file (any format ffmpeg knows by its extension, e.g. .mp4). Throws
    // std::runtime_error naming the file when ffmpeg is not on PATH or cannot start.
    void startVideo(const std::filesystem::path& file, int width, int height, double fps);
    // Adds the image of output frame `frame` (RGBA, rows top-down).
    void add(int frame, const std::vector<std::uint8_t>& rgba);
    // Finishes the file(s); returns how many frames were written.
    int stop();

    bool active() const { return active_; }
    // After stop(): ffmpeg ended with an error (the video may be unusable).
    bool failed() const { return failed_; }
    bool video() const { return pipe_ != nullptr; }
    const std::filesystem::path& target() const { return target_; }
    int frames() const { return written_; }
    int width() const { return width_; }
    int height() const { return height_; }

private:
    void write(const std::vector<std::uint8_t>& rgba);
    void begin(int width, int height);
    void openPipe(const std::filesystem::path& file, double fps);

    bool active_ = false, failed_ = false;
    std::FILE* pipe_ = nullptr;
    std::filesystem::path target_, lastPng_;
    int width_ = 0, height_ = 0;
    int lastFrame_ = -1;
    int written_ = 0;
};

}  // namespace sph::app
