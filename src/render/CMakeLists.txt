# Rendering: OpenGL 3.3 core through glad, offscreen (OSMesa) or in a GLFW window, with ImGui
# drawn by our own renderer. Shaders are read at run time from a shader directory so they
# can be edited while the program runs.
add_library(sph_render STATIC
  GlLoader.cpp
  OffscreenContext.cpp
  WindowContext.cpp
  ShaderProgram.cpp
  Camera.cpp
  ColorMap.cpp
  ParticleRenderer.cpp
  SolidRenderer.cpp
  ImGuiRenderer.cpp
  Legend.cpp
  ImageWriter.cpp
  Readback.cpp
  ViewRenderer.cpp
  WindowRenderer.cpp
  HeadlessRenderer.cpp
  Framebuffer.cpp
  SurfaceRenderer.cpp
  NeighborCount.cpp
)
target_include_directories(sph_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sph_render PUBLIC
  sph sph_script glad glfw PkgConfig::OSMESA PkgConfig::IMGUI PkgConfig::STB glm::glm)
target_compile_definitions(sph_render PRIVATE SPHSIM_SHADER_DIR="${SPHSIM_SOURCE_DIR}/shaders")
