#include "Recorder.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string_view>

#include <fmt/core.h>

#include "ImageWriter.h"

namespace sph::app {

namespace {
// A longer gap (a stall, a reset) is not worth repeating a frame for.
constexpr int kMaxRepeat = 30;

std::string shellQuote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}
}  // namespace

std::filesystem::path nextFreePath(const std::filesystem::path& dir, const std::string& stem, const std::string& ext) {
    for (int i = 1;; ++i) {
        std::filesystem::path p = dir / fmt::format("{}_{:04d}{}{}", stem, i, ext.empty() ? "" : ".", ext);
        if (!std::filesystem::exists(p)) return p;
    }
}

bool ffmpegOnPath() {
    const char* path = std::getenv("PATH");
    if (!path) return false;
    std::string_view rest(path);
    while (true) {
        const auto colon = rest.find(':');
        const std::string dir(rest.substr(0, colon));
        const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/ffmpeg";
        if (::access(candidate.c_str(), X_OK) == 0) return true;
        if (colon == std::string_view::npos) return false;
        rest.remove_prefix(colon + 1);
    }
}

Recorder::~Recorder() { stop(); }

void Recorder::begin(int width, int height) {
    stop();
    if (width <= 0 || height <= 0 || width % 2 || height % 2)
        throw std::runtime_error(fmt::format("cannot record {} x {} frames (even sizes only)", width, height));
    width_ = width;
    height_ = height;
    lastFrame_ = -1;
    written_ = 0;
    lastPng_.clear();
    failed_ = false;
}

void Recorder::openPipe(const std::filesystem::path& file, double fps) {
    // Raw RGBA in, rows top-down; yuv420p out for players that know nothing else.
    const std::string cmd =
        fmt::format("ffmpeg -loglevel error -y -f rawvideo -pix_fmt rgba -s {}x{} -r {:g} -i - -pix_fmt yuv420p {}",
                    width_, height_, fps, shellQuote(file.string()));
    pipe_ = ::popen(cmd.c_str(), "w");
    if (!pipe_) throw std::runtime_error("cannot start ffmpeg for " + file.string() + ": " + std::strerror(errno));
    target_ = file;
    active_ = true;
}

std::filesystem::path Recorder::start(const std::filesystem::path& outDir, int width, int height, double fps,
                                      bool allowVideo) {
    begin(width, height);
    std::filesystem::create_directories(outDir);
    if (allowVideo && ffmpegOnPath()) {
        openPipe(nextFreePath(outDir, "recording", "mp4"), fps);
    } else {
        target_ = nextFreePath(outDir, "recording", "");
        std::filesystem::create_directories(target_);
        active_ = true;
    }
    return target_;
}

void Recorder::startVideo(const std::filesystem::path& file, int width, int height, double fps) {
    begin(width, height);
    if (!ffmpegOnPath()) throw std::runtime_error(file.string() + ": recording a video needs ffmpeg on PATH");
    openPipe(file, fps);
}

void Recorder::write(const std::vector<std::uint8_t>& rgba) {
    if (pipe_) {
        if (std::fwrite(rgba.data(), 1, rgba.size(), pipe_) != rgba.size()) {
            stop();
            throw std::runtime_error("ffmpeg stopped taking frames; the recording ended");
        }
    } else {
        const auto path = target_ / fmt::format("frame_{:06d}.png", written_ + 1);
        render::writePng(path, width_, height_, rgba);
        lastPng_ = path;
    }
    ++written_;
}

void Recorder::add(int frame, const std::vector<std::uint8_t>& rgba) {
    if (!active_) return;
    if (rgba.size() != static_cast<std::size_t>(width_) * height_ * 4)
        throw std::runtime_error("the window changed size; the recording ended");
    const int gap = lastFrame_ >= 0 && frame > lastFrame_ ? frame - lastFrame_ : 1;
    // Hold the picture for the frames the display skipped (for PNGs, hard links to the last
    // file, which cost no space).
    for (int k = 1; k < std::min(gap, kMaxRepeat); ++k) {
        if (pipe_) {
            write(rgba);
        } else if (!lastPng_.empty()) {
            const auto path = target_ / fmt::format("frame_{:06d}.png", written_ + 1);
            std::error_code ec;
            std::filesystem::create_hard_link(lastPng_, path, ec);
            if (ec) std::filesystem::copy_file(lastPng_, path, ec);
            ++written_;
        }
    }
    write(rgba);
    lastFrame_ = frame;
}

int Recorder::stop() {
    if (!active_) return 0;
    active_ = false;
    if (pipe_) {
        failed_ = ::pclose(pipe_) != 0;
        pipe_ = nullptr;
    }
    return written_;
}

}  // namespace sph::app
