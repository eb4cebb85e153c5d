# The application: command line, threads and snapshot exchange, the runs, bench and report.
add_library(sph_app STATIC
  Options.cpp
  Simulation.cpp
  FrameLoop.cpp
  AutoRange.cpp
  FrameRecord.cpp
  Progress.cpp
  HeadlessRun.cpp
  Checkpoint.cpp
  OutputPaths.cpp
  Validation.cpp ValidationRuns.cpp SvgPlot.cpp Report.cpp MarinValidation.cpp
  Bench.cpp
  ParamsDoc.cpp
  SimulationThread.cpp
  Recorder.cpp
  Panels.cpp
  StatusLog.cpp
  ProbesPanel.cpp
  KeyBindings.cpp
  WindowInput.cpp
  WindowRun.cpp
  DataPaths.cpp
  Scenes.cpp
)
target_include_directories(sph_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Only DataPaths.cpp knows the source and build trees (for a run from the build tree), and the
# version header.
set_source_files_properties(DataPaths.cpp PROPERTIES
  COMPILE_DEFINITIONS "SPHSIM_SOURCE_DIR=\"${SPHSIM_SOURCE_DIR}\";SPHSIM_BINARY_DIR=\"${CMAKE_BINARY_DIR}\";SPHSIM_INSTALL_DATA_REL=\"${SPHSIM_INSTALL_DATA_REL}\""
  INCLUDE_DIRECTORIES "${CMAKE_BINARY_DIR}/generated")
target_link_libraries(sph_app PUBLIC sph sph_script sph_render CLI11::CLI11 fmt::fmt Threads::Threads)
# The window: GLFW and ImGui's GLFW platform backend (in Debian's libimgui.a). ImGui's draw data
# goes through sph::render::ImGuiRenderer, never ImGui's own OpenGL backend, which would load
# a second copy of the GL entry points behind glad's back.
target_link_libraries(sph_app PUBLIC glfw PkgConfig::IMGUI)

# Checking the threads of the window run (simulation thread, render thread, file watcher) with
# the thread sanitizer:
#
#   cmake -S . -B build-tsan -DSPHSIM_TSAN=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSPHSIM_BUILD_TESTS=OFF
#   cmake --build build-tsan --target sphsim -j2
#   OMP_NUM_THREADS=1 TSAN_OPTIONS="suppressions=$PWD/tests/app/tsan.supp" \
#     xvfb-run -a build-tsan/sphsim tests/app/scenes/small_tank.lua --threads 1 \
#       --quit-after-frames 30 --screenshot /tmp/tsan.png
#
# It exits 0 with no report. The solver must run on one thread (--threads 1): libgomp is not
# built with the sanitizer, so every OpenMP region reports races between the simulation thread's
# stack and the worker threads that the sanitizer cannot see synchronise (false positives, and
# slow enough to look like a hang). The suppressions file hides Mesa's llvmpipe threads for the
# same reason.
add_executable(sphsim main.cpp)
target_link_libraries(sphsim PRIVATE sph_app)
# build/sphsim, the path the README uses.
set_target_properties(sphsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
