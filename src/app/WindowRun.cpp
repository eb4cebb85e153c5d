// The window run: the main thread owns the GLFW window and its GL 3.3 core context and draws
// the newest published frame at display rate; a SimulationThread steps the scene.
//
// Key bindings (keys are ignored while an ImGui text field has the keyboard; the mouse is
// ignored over a panel):
//
//   Space               pause / resume
//   N                   single step: one output frame, then pause
//   R                   reset: rebuild the scene from the script as it is now
//   F                   real time (simulated time = wall time x speed) / as fast as possible
//   + / -               double / halve the speed (real time)
//   C                   colour by: speed, density, pressure, kind
//   P                   screenshot: PNG of the view (without panels) in the --out folder
//   V                   start / stop recording (video through ffmpeg if on PATH, else PNGs)
//   G                   show / hide the panels
//   H, F1               help (this list)
//   Home                back to the scene's camera
//   Esc, Q              quit
//   Left drag           orbit
//   Right / middle drag pan
//   Wheel               zoom
//   Arrows              orbit;  Shift+arrows: pan;  Page Up / Page Down: zoom
#include "WindowRun.h"

#include <glad/gl.h>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <backends/imgui_impl_glfw.h>
#include <imgui.h>

#include <csignal>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <thread>
#include <filesystem>
#include <memory>

#include "Camera.h"
#include "HeadlessRun.h"
#include "ImGuiRenderer.h"
#include "ImageWriter.h"
#include "Legend.h"
#include "Panels.h"
#include "ProbesPanel.h"
#include "ParticleRenderer.h"
#include "Recorder.h"
#include "Stopwatch.h"
#include "SimulationThread.h"
#include "WindowContext.h"

namespace sph::app {

const std::vector<KeyBinding>& keyBindings() {
    static const std::vector<KeyBinding> bindings = {
        {"Space", "pause / resume"},
        {"N", "single step: one output frame, then pause"},
        {"R", "reset: rebuild the scene from the script"},
        {"F", "real time / as fast as possible"},
        {"+ / -", "double / halve the speed"},
        {"C", "colour by speed, density, pressure, vorticity, kind"},
        {"P", "screenshot (PNG in the --out folder)"},
        {"V", "start / stop recording"},
        {"G", "show / hide the panels"},
        {"H, F1", "this help"},
        {"Home", "back to the scene's camera"},
        {"Esc, Q", "quit"},
        {"left drag", "orbit"},
        {"right / middle drag", "pan"},
        {"wheel", "zoom"},
        {"arrows", "orbit (Shift: pan)"},
        {"Page Up / Down", "zoom"},
    };
    return bindings;
}

namespace {



bool sameCamera(const CameraDesc& a, const CameraDesc& b) {
    return a.eye == b.eye && a.target == b.target && a.up == b.up && a.fovDegrees == b.fovDegrees;
}

// Everything the window run holds. Members are declared in the order they must be built;
// they are destroyed in reverse, so the GL objects go while the context still exists and the
// simulation thread stops before anything it could be waiting on.
class WindowApp {
public:
    WindowApp(const RunOptions& options, std::unique_ptr<Simulation> sim, std::unique_ptr<render::WindowContext> window);
    ~WindowApp();
    int run();

private:
    static WindowApp& of(GLFWwindow* w) { return *static_cast<WindowApp*>(glfwGetWindowUserPointer(w)); }
    static void onMouseButton(GLFWwindow* w, int button, int action, int mods);
    static void onScroll(GLFWwindow* w, double dx, double dy);
    static void onKey(GLFWwindow* w, int key, int scancode, int action, int mods);
    void key(int key, int mods);

    void applyDrag();
    void takeFrame(const SimFrame& f);
    void drawScene(const SimFrame& f, int width, int height);
    void renderLists(bool foreground);
    std::vector<std::uint8_t> readPixels(int width, int height);  // rows bottom-up
    void screenshot(const std::filesystem::path& path, int width, int height);
    void toggleRecording(int width, int height);
    void checkShaders();
    void release();

    const RunOptions& options_;
    std::unique_ptr<render::WindowContext> window_;
    ImGuiContext* imgui_ = nullptr;
    bool imguiBackend_ = false;
    std::unique_ptr<render::ParticleRenderer> particles_;
    std::unique_ptr<render::ImGuiRenderer> gui_;
    render::Camera camera_;
    CameraDesc sceneCamera_;
    int seenResets_ = 0;
    Recorder recorder_;
    TimingHistory timings_;
    UiInfo ui_;
    std::unique_ptr<SimulationThread> sim_;
    std::unique_ptr<Panels> panels_;

    // Mouse drag: which button, and where the cursor was last frame.
    int dragButton_ = -1;
    double lastX_ = 0.0, lastY_ = 0.0;
    ColorBy colorBy_ = ColorBy::Speed;  // as last published, for C
    double speed_ = 1.0;
    bool realTime_ = true;
    bool screenshotRequested_ = false, recordRequested_ = false, quit_ = false;
    double uploadMs_ = 0.0;
    bool timingPending_ = false;
    std::string lastShaderErrors_;
};

WindowApp::WindowApp(const RunOptions& options, std::unique_ptr<Simulation> sim,
                     std::unique_ptr<render::WindowContext> window)
    : options_(options), window_(std::move(window)) {
    const std::filesystem::path shaders = std::filesystem::path(dataDir()) / "shaders";
    IMGUI_CHECKVERSION();
    imgui_ = ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;  // panel layout is not saved next to the user's files
    ImGui::StyleColorsDark();

    // Our callbacks first: ImGui's backend chains to the callbacks installed before it.
    GLFWwindow* w = window_->window();
    glfwSetWindowUserPointer(w, this);
    glfwSetMouseButtonCallback(w, onMouseButton);
    glfwSetScrollCallback(w, onScroll);
    glfwSetKeyCallback(w, onKey);
    ImGui_ImplGlfw_InitForOpenGL(w, true);
    imguiBackend_ = true;

    try {
        window_->makeCurrent();
        particles_ = std::make_unique<render::ParticleRenderer>(shaders);  // throws ShaderError
        gui_ = std::make_unique<render::ImGuiRenderer>(shaders);
    } catch (...) {
        release();  // no destructor runs for a constructor that throws
        throw;
    }

    sceneCamera_ = sim->renderOptions().camera;
    camera_ = render::Camera(sceneCamera_);
    seenResets_ = sim->resets();
    ui_.watching = options.watch;

    SimulationThread::Options so;
    // --quit-after-frames N (and --frames N) stop the simulation at frame N, so the last
    // picture is of that frame and not of whichever frame the solver had reached.
    so.pauseAtFrame = options.quitAfterFrames >= 0 ? options.quitAfterFrames : options.frames;
    sim_ = std::make_unique<SimulationThread>(std::move(sim), so);
    panels_ = std::make_unique<Panels>(*sim_);
}

WindowApp::~WindowApp() { release(); }

void WindowApp::release() {
    panels_.reset();
    sim_.reset();  // joins the simulation thread
    recorder_.stop();
    if (window_) window_->makeCurrent();
    gui_.reset();
    particles_.reset();
    if (imguiBackend_) ImGui_ImplGlfw_Shutdown();
    imguiBackend_ = false;
    if (imgui_) ImGui::DestroyContext(imgui_);
    imgui_ = nullptr;
}

void WindowApp::onMouseButton(GLFWwindow* w, int button, int action, int) {
    WindowApp& app = of(w);
    if (action == GLFW_PRESS && app.dragButton_ < 0 && !ImGui::GetIO().WantCaptureMouse) {
        app.dragButton_ = button;
        glfwGetCursorPos(w, &app.lastX_, &app.lastY_);
    } else if (action == GLFW_RELEASE && button == app.dragButton_) {
        app.dragButton_ = -1;
    }
}

void WindowApp::onScroll(GLFWwindow* w, double, double dy) {
    if (ImGui::GetIO().WantCaptureMouse) return;
    of(w).camera_.zoom(static_cast<float>(std::pow(0.9, dy)));
}

void WindowApp::onKey(GLFWwindow* w, int key, int, int action, int mods) {
    if (action == GLFW_RELEASE || ImGui::GetIO().WantCaptureKeyboard) return;
    of(w).key(key, mods);
}

void WindowApp::key(int key, int mods) {
    const bool shift = (mods & GLFW_MOD_SHIFT) != 0;
    const float turn = 0.05f;
    const int fbHeight = window_->framebufferSize().y;
    switch (key) {
    case GLFW_KEY_SPACE: sim_->togglePause(); break;
    case GLFW_KEY_N: sim_->step(); break;
    case GLFW_KEY_R: sim_->reset(); break;
    case GLFW_KEY_F: sim_->setRealTime(!realTime_); realTime_ = !realTime_; break;
    case GLFW_KEY_EQUAL:
    case GLFW_KEY_KP_ADD: speed_ = std::min(speed_ * 2.0, SimulationThread::kMaxSpeed); sim_->setSpeed(speed_); break;
    case GLFW_KEY_MINUS:
    case GLFW_KEY_KP_SUBTRACT: speed_ = std::max(speed_ * 0.5, SimulationThread::kMinSpeed); sim_->setSpeed(speed_); break;
    case GLFW_KEY_C: {
        const ColorBy next = nextColorMode(colorBy_);
        sim_->post([next](Simulation& s) { s.renderOptions().colorBy = next; }, "render:color_by");
        colorBy_ = next;
        break;
    }
    case GLFW_KEY_P: screenshotRequested_ = true; break;
    case GLFW_KEY_V: recordRequested_ = true; break;
    case GLFW_KEY_G: panels_->visible = !panels_->visible; break;
    case GLFW_KEY_H:
    case GLFW_KEY_F1: panels_->showHelp = !panels_->showHelp; break;
    case GLFW_KEY_HOME: camera_ = render::Camera(sceneCamera_); break;
    case GLFW_KEY_ESCAPE:
    case GLFW_KEY_Q: quit_ = true; break;
    case GLFW_KEY_LEFT: shift ? camera_.pan(-20, 0, fbHeight) : camera_.orbit(turn, 0); break;
    case GLFW_KEY_RIGHT: shift ? camera_.pan(20, 0, fbHeight) : camera_.orbit(-turn, 0); break;
    case GLFW_KEY_UP: shift ? camera_.pan(0, -20, fbHeight) : camera_.orbit(0, turn); break;
    case GLFW_KEY_DOWN: shift ? camera_.pan(0, 20, fbHeight) : camera_.orbit(0, -turn); break;
    case GLFW_KEY_PAGE_UP: camera_.zoom(0.9f); break;
    case GLFW_KEY_PAGE_DOWN: camera_.zoom(1.0f / 0.9f); break;
    default: break;
    }
}

void WindowApp::applyDrag() {
    if (dragButton_ < 0) return;
    double x, y;
    glfwGetCursorPos(window_->window(), &x, &y);
    // Cursor positions are in screen coordinates; pan works in framebuffer pixels.
    const glm::ivec2 fb = window_->framebufferSize(), win = window_->windowSize();
    const float sx = win.x > 0 ? static_cast<float>(fb.x) / win.x : 1.0f;
    const float sy = win.y > 0 ? static_cast<float>(fb.y) / win.y : 1.0f;
    const float dx = static_cast<float>(x - lastX_), dy = static_cast<float>(y - lastY_);
    lastX_ = x;
    lastY_ = y;
    if (dx == 0.0f && dy == 0.0f) return;
    if (dragButton_ == GLFW_MOUSE_BUTTON_LEFT) camera_.orbit(-0.008f * dx, 0.008f * dy);
    else camera_.pan(dx * sx, dy * sy, fb.y);
}

void WindowApp::takeFrame(const SimFrame& f) {
    const auto t0 = Clock::now();
    particles_->upload(f.snapshot);
    uploadMs_ = msSince(t0);
    timingPending_ = f.status.newFrame;
    colorBy_ = f.status.render.colorBy;
    speed_ = f.status.speed;
    realTime_ = f.status.realTime;
    // The scene's camera applies at the start, after a reset, and when a saved edit changed
    // it; otherwise the view stays where the user turned it.
    if (f.status.resets != seenResets_ || !sameCamera(f.status.render.camera, sceneCamera_)) {
        seenResets_ = f.status.resets;
        sceneCamera_ = f.status.render.camera;
        camera_ = render::Camera(sceneCamera_);
    }
}

void WindowApp::drawScene(const SimFrame& f, int width, int height) {
    glViewport(0, 0, width, height);
    particles_->draw(camera_, f.status.render, width, height);
    renderLists(true);  // the legend
}

// Draws either the foreground list (the legend) or everything else (the panels), so pictures
// can be taken of the view with its legend but without the panels.
void WindowApp::renderLists(bool foreground) {
    ImDrawData* all = ImGui::GetDrawData();
    if (!all || !all->Valid) return;
    const ImDrawList* fg = ImGui::GetForegroundDrawList();
    ImVector<ImDrawList*> lists;
    ImDrawData part = *all;
    part.TotalVtxCount = part.TotalIdxCount = 0;
    for (int i = 0; i < all->CmdListsCount; ++i)
        if ((all->CmdLists[i] == fg) == foreground) {
            lists.push_back(all->CmdLists[i]);
            part.TotalVtxCount += all->CmdLists[i]->VtxBuffer.Size;
            part.TotalIdxCount += all->CmdLists[i]->IdxBuffer.Size;
        }
    part.CmdLists = lists.Data;
    part.CmdListsCount = lists.Size;
    gui_->render(&part);
}

std::vector<std::uint8_t> WindowApp::readPixels(int width, int height) {
    std::vector<std::uint8_t> rgba(static_cast<std::size_t>(width) * height * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadBuffer(GL_BACK);
    glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    // The window's alpha is whatever blending left; pictures are opaque.
    for (std::size_t i = 3; i < rgba.size(); i += 4) rgba[i] = 255;
    return rgba;
}

void WindowApp::screenshot(const std::filesystem::path& path, int width, int height) {
    std::vector<std::uint8_t> rgba = readPixels(width, height);
    const std::size_t rowBytes = static_cast<std::size_t>(width) * 4;
    std::vector<std::uint8_t> topDown(rgba.size());
    for (int y = 0; y < height; ++y)
        std::memcpy(topDown.data() + y * rowBytes, rgba.data() + (height - 1 - y) * rowBytes, rowBytes);
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
    render::writePng(path, width, height, topDown);
}

void WindowApp::toggleRecording(int width, int height) {
    if (recorder_.active()) {
        const int n = recorder_.stop();
        ui_.message = "recorded " + std::to_string(n) + " frames to " + recorder_.target().string();
        std::fprintf(stderr, "sphsim: %s\n", ui_.message.c_str());
        return;
    }
    try {
        const double fps = sim_->frames().front().status.fps;
        const auto target = recorder_.start(options_.outDir, width & ~1, height & ~1, fps);
        ui_.message = "recording to " + target.string();
    } catch (const std::exception& e) {
        ui_.message = e.what();
    }
    std::fprintf(stderr, "sphsim: %s\n", ui_.message.c_str());
}

void WindowApp::checkShaders() {
    if (particles_->reloadShaders() || gui_->reloadShaders()) std::fprintf(stderr, "sphsim: shaders reloaded\n");
    std::string errors = particles_->shaderErrors();
    if (!gui_->shader().lastError().empty()) errors += (errors.empty() ? "" : "\n") + gui_->shader().lastError();
    if (errors != lastShaderErrors_ && !errors.empty()) std::fprintf(stderr, "sphsim: %s\n", errors.c_str());
    lastShaderErrors_ = errors;
    ui_.shaderErrors = errors;
}

int WindowApp::run() {
    TripleBuffer<SimFrame>& frames = sim_->frames();
    // The simulation publishes its initial state at once; wait for it rather than draw an
    // empty first frame.
    for (int i = 0; i < 500 && !frames.hasFresh(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(2));

    auto lastFrameTime = Clock::now();
    int exitCode = kExitOk;
    bool finalFrameShown = false;
    while (!quit_ && !window_->shouldClose()) {
        glfwPollEvents();
        applyDrag();
        const bool fresh = frames.acquire();
        const SimFrame& f = frames.front();
        if (fresh) takeFrame(f);
        checkShaders();

        const glm::ivec2 fb = window_->framebufferSize();
        if (fb.x <= 0 || fb.y <= 0) {  // minimised: nothing to draw
            glfwWaitEventsTimeout(0.05);
            continue;
        }

        ImGui_ImplGlfw_NewFrame();
        ImGui::NewFrame();
        const ImGuiIO& io = ImGui::GetIO();
        render::drawLegend(ImGui::GetForegroundDrawList(), io.DisplaySize.x, io.DisplaySize.y,
                           render::legendFor(f.snapshot, f.status.render));
        drawProbeMarkers(ImGui::GetForegroundDrawList(), f, camera_, io.DisplaySize.x, io.DisplaySize.y);
        ui_.recording = recorder_.active();
        ui_.recordTarget = recorder_.target().string();
        ui_.recordedFrames = recorder_.frames();
        const PanelActions actions = panels_->draw(f, timings_, ui_);
        ImGui::Render();

        // Draw, timed to glFinish: GL queues work, so without it we would time the queueing.
        glFinish();
        const auto t0 = Clock::now();
        drawScene(f, fb.x, fb.y);
        glFinish();
        const double drawMs = msSince(t0);
        if (timingPending_) {
            timingPending_ = false;
            FrameTimingRow r;
            r.neighbor = static_cast<float>(f.snapshot.stats.neighborMs);
            r.simulate = static_cast<float>(f.snapshot.stats.simulateMs);
            r.graphicsUpdate = static_cast<float>(f.status.fillMs + uploadMs_);
            r.draw = static_cast<float>(drawMs);
            r.total = static_cast<float>(f.status.advanceMs + f.status.fillMs + uploadMs_ + drawMs);
            timings_.add(r);
        }

        // Pictures: the view with its legend, before the panels are drawn over it.
        if (screenshotRequested_ || actions.screenshot) {
            screenshotRequested_ = false;
            try {
                const auto path = nextFreePath(options_.outDir, "screenshot", "png");
                screenshot(path, fb.x, fb.y);
                ui_.message = "screenshot " + path.string();
            } catch (const std::exception& e) {
                ui_.message = e.what();
            }
            std::fprintf(stderr, "sphsim: %s\n", ui_.message.c_str());
        }
        if (recordRequested_ || actions.toggleRecording) {
            recordRequested_ = false;
            toggleRecording(fb.x, fb.y);
        }
        if (recorder_.active() && fresh && f.status.newFrame) {
            try {
                if (fb.x / 2 * 2 != recorder_.width() || fb.y / 2 * 2 != recorder_.height())
                    throw std::runtime_error("the window changed size; the recording ended");
                recorder_.add(f.status.frame, readPixels(recorder_.width(), recorder_.height()));
            } catch (const std::exception& e) {
                recorder_.stop();
                ui_.message = e.what();
                std::fprintf(stderr, "sphsim: %s\n", ui_.message.c_str());
            }
        }
        if (actions.resetCamera) camera_ = render::Camera(sceneCamera_);

        renderLists(false);
        window_->swapBuffers();

        const double dt = std::chrono::duration<double>(Clock::now() - lastFrameTime).count();
        lastFrameTime = Clock::now();
        if (dt > 0) ui_.displayFps = ui_.displayFps > 0 ? 0.9 * ui_.displayFps + 0.1 / dt : 1.0 / dt;

        if (options_.quitAfterFrames >= 0) {
            if (f.status.frame >= options_.quitAfterFrames) {
                // One more pass so the frame that reached the count is on screen for the end.
                if (finalFrameShown) quit_ = true;
                finalFrameShown = true;
            } else if (!f.status.runError.empty()) {
                std::fprintf(stderr, "sphsim: stopped before frame %d: %s\n", options_.quitAfterFrames,
                             f.status.runError.c_str());
                exitCode = f.status.diverged ? kExitDiverged : kExitBadInput;
                quit_ = true;
            }
        }
    }

    if (!options_.screenshot.empty()) {
        // The last frame again, into the back buffer, with nothing but its legend.
        const SimFrame& f = frames.front();
        const glm::ivec2 fb = window_->framebufferSize();
        ImGui_ImplGlfw_NewFrame();
        ImGui::NewFrame();
        const ImGuiIO& io = ImGui::GetIO();
        render::drawLegend(ImGui::GetForegroundDrawList(), io.DisplaySize.x, io.DisplaySize.y,
                           render::legendFor(f.snapshot, f.status.render));
        ImGui::Render();
        try {
            drawScene(f, fb.x, fb.y);
            screenshot(options_.screenshot, fb.x, fb.y);
            std::fprintf(stderr, "sphsim: wrote %s (frame %d)\n", options_.screenshot.c_str(), f.status.frame);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "sphsim: %s\n", e.what());
            if (exitCode == kExitOk) exitCode = kExitBadInput;
        }
    }
    if (recorder_.active()) {
        const int n = recorder_.stop();
        std::fprintf(stderr, "sphsim: recorded %d frames to %s\n", n, recorder_.target().string().c_str());
    }
    return exitCode;
}

}  // namespace

int runWindow(const RunOptions& options) {
    std::unique_ptr<Simulation> sim = Simulation::open(options.scene, options.sets, options.watch, options.probesFile);
    if (!sim) return kExitBadInput;

    std::unique_ptr<render::WindowContext> window;
    try {
        render::WindowOptions wo;
        // The scene's image size, but big enough for the panels beside the view.
        wo.width = std::max(sim->renderOptions().width, 1024);
        wo.height = std::max(sim->renderOptions().height, 640);
        wo.title = "sphsim - " + sim->scene().name;
        window = std::make_unique<render::WindowContext>(wo);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "sphsim: %s\n", e.what());
        return kExitNoWindow;
    }
    // A recording pipe to ffmpeg that closes must end the recording, not the program.
    std::signal(SIGPIPE, SIG_IGN);

    const Solver& s = sim->solver();
    std::fprintf(stderr, "sphsim: %s - %zu fluid + %zu obstacle particles in a window (H for help)\n",
                 sim->scene().name.c_str(), s.fluidCount(), s.obstacleCount());
    try {
        WindowApp app(options, std::move(sim), std::move(window));
        return app.run();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "sphsim: %s\n", e.what());
        return kExitBadInput;
    }
}

}  // namespace sph::app
