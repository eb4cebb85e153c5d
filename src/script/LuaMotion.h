// An obstacle's motion given by a Lua function of time.
//
// The scene writes motion = function(t) return {dx, dy, dz} [, {vx, vy, vz}] end: the
// displacement from the obstacle's declared position and, optionally, its velocity (without
// it the solver differentiates the position). The sph::ObstacleMotion made here keeps the Lua
// state alive, runs each call under the state's per-call instruction budget and checks what the
// function returns, so a broken motion stops the run with the function's file and line.
#pragma once

#include <memory>
#include <string>

#include <glm/glm.hpp>

#include "LuaValue.h"
#include "Scene.h"

namespace sph::script {

class LuaState;

// function: a LuaValue of type Function read from state. The pose's position is the
// displacement the function returns (the solver adds the obstacle's declared centre).
// Calls throw ScriptError.
sph::ObstacleMotion makeLuaMotion(std::shared_ptr<LuaState> state, const LuaValue& function,
                                  std::string obstacleName);

}  // namespace sph::script
