# The application: command line, threads and snapshot exchange, the runs, bench and report.
add_library(sph_app STATIC
  Options.cpp
  Simulation.cpp
  FrameRecord.cpp
  Progress.cpp
  HeadlessRun.cpp
)
target_include_directories(sph_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(sph_app PRIVATE
  SPHSIM_SOURCE_DIR="${SPHSIM_SOURCE_DIR}"
  SPHSIM_VERSION="${PROJECT_VERSION}")
target_link_libraries(sph_app PUBLIC sph sph_script sph_render CLI11::CLI11 fmt::fmt Threads::Threads)

add_executable(sphsim main.cpp)
target_link_libraries(sphsim PRIVATE sph_app)
