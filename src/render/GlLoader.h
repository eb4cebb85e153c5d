// Which loader filled glad's function pointers. glad keeps one global set of pointers, but
// OSMesa's and GLX's entry points are not interchangeable: a pointer from
// OSMesaGetProcAddress dispatches through Mesa's own table, one from glfwGetProcAddress
// through libglvnd's. A context therefore reloads glad when it becomes current after a
// context of the other kind. Rendering happens on one thread at a time.
#pragma once

#include <glad/gl.h>

namespace sph::render::detail {

enum class GlLoader { None, OSMesa, Glfw };

// Loads the GL 3.3 core entry points with load unless they were last loaded by the same
// loader. Throws std::runtime_error when glad finds no usable GL.
void ensureGlLoaded(GlLoader which, GLADloadfunc load);

// Called when the library behind a loader goes away (glfwTerminate may unload libGL), so the
// next context of that kind loads afresh.
void forgetGlLoader(GlLoader which);

}  // namespace sph::render::detail
