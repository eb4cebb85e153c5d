# The solver: no GL, no Lua, no ImGui.
add_library(sph STATIC
  Params.cpp
  Probes.cpp
  Scene.cpp
  ParticleSet.cpp
  HashGrid.cpp
  SortedGrid.cpp
  Solver.cpp
  SolverBoundaries.cpp
  SolverPairs.cpp
  Export.cpp
  WallIntegrals.cpp
)
target_include_directories(sph PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sph PUBLIC glm::glm OpenMP::OpenMP_CXX)
# Simd.h passes 8-lane vectors between inline functions; the ABI note is irrelevant there.
target_compile_options(sph PRIVATE -Wno-psabi)
