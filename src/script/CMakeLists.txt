# The scene layer: Lua scene files -> sph::SceneDesc, in a sandboxed Lua state.
add_library(sph_script STATIC
  LuaState.cpp
  SandboxLib.cpp
  LuaValue.cpp
  TableReader.cpp
  LuaMotion.cpp
  ShapeObjects.cpp
  SceneBuilder.cpp
  ProbeReader.cpp
  SceneLoader.cpp
  FileWatcher.cpp
)
target_include_directories(sph_script PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sph_script PUBLIC sph PkgConfig::LUA Threads::Threads)
