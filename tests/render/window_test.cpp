// A window needs an X display (Xvfb is fine); without one the test says so and passes.
#include <doctest/doctest.h>

#include <glad/gl.h>

#include <cstdlib>

#include "OffscreenContext.h"
#include "WindowContext.h"

using namespace sph::render;

TEST_CASE("a GLFW window has a 3.3 core context, and offscreen rendering still works after it") {
    if (!std::getenv("DISPLAY")) {
        MESSAGE("skipped: no DISPLAY (run under Xvfb to test the window)");
        return;
    }
    {
        WindowOptions options;
        options.width = 64;
        options.height = 48;
        options.visible = false;
        options.vsync = false;
        WindowContext window(options);
        REQUIRE(window.window() != nullptr);
        const glm::ivec2 fb = window.framebufferSize();
        CHECK(fb.x > 0);
        CHECK(fb.y > 0);
        GLint major = 0, minor = 0, mask = 0;
        glGetIntegerv(GL_MAJOR_VERSION, &major);
        glGetIntegerv(GL_MINOR_VERSION, &minor);
        glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &mask);
        CHECK(major * 10 + minor >= 33);
        CHECK((mask & GL_CONTEXT_CORE_PROFILE_BIT) != 0);

        glViewport(0, 0, fb.x, fb.y);
        glClearColor(0, 1, 0, 1);
        glClear(GL_COLOR_BUFFER_BIT);
        unsigned char p[4] = {};
        glReadBuffer(GL_BACK);
        glReadPixels(0, 0, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, p);
        CHECK(p[1] == 255);
        window.swapBuffers();
        CHECK_FALSE(window.shouldClose());
    }
    // glad's pointers came from GLX; the offscreen context must load its own.
    OffscreenContext ctx(4, 4);
    glClearColor(1, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    CHECK(ctx.readRgba()[0] == 255);
}
