#include "LuaMotion.h"

#include <lua.hpp>

#include <cmath>
#include <cstdio>
#include <optional>

#include "LuaState.h"
#include "ScriptError.h"

namespace sph::script {

namespace {

// Reads {x, y, z} at index with raw access; returns nullopt if it is anything else.
std::optional<glm::vec3> readTriple(lua_State* L, int index) {
    if (lua_type(L, index) != LUA_TTABLE || lua_rawlen(L, index) != 3) return std::nullopt;
    double v[3];
    for (int k = 0; k < 3; ++k) {
        const bool ok = lua_rawgeti(L, index, k + 1) == LUA_TNUMBER;
        v[k] = ok ? lua_tonumber(L, -1) : 0.0;
        lua_pop(L, 1);
        if (!ok || !std::isfinite(v[k])) return std::nullopt;
    }
    return glm::vec3(static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]));
}

std::string describe(lua_State* L, int index) {
    const int t = lua_type(L, index);
    if (t == LUA_TTABLE && lua_rawlen(L, index) == 3) {
        for (int k = 1; k <= 3; ++k) {
            const int type = lua_rawgeti(L, index, k);
            const double v = lua_tonumber(L, -1);
            lua_pop(L, 1);
            char buf[96];
            if (type != LUA_TNUMBER) {
                std::snprintf(buf, sizeof buf, "a table whose entry %d is a %s", k, lua_typename(L, type));
                return buf;
            }
            if (!std::isfinite(v)) {
                std::snprintf(buf, sizeof buf, "a table whose entry %d is %s", k,
                              std::isnan(v) ? "nan" : v > 0 ? "inf" : "-inf");
                return buf;
            }
        }
    }
    if (t == LUA_TTABLE) return "a table of " + std::to_string(lua_rawlen(L, index)) + " entries";
    return std::string(t == LUA_TNIL ? "" : "a ") + lua_typename(L, t);
}

}  // namespace

sph::ObstacleMotion makeLuaMotion(std::shared_ptr<LuaState> state, const LuaValue& function,
                                  std::string obstacleName) {
    const int ref = function.functionRef;
    const std::string chunk = function.chunk;
    const int line = function.line;
    return [state = std::move(state), ref, chunk, line,
            name = std::move(obstacleName)](double t) -> sph::ObstaclePose {
        char when[64];
        std::snprintf(when, sizeof when, "%g", t);
        const std::string prefix = "motion of '" + name + "' at t = " + when + ": ";

        std::lock_guard lock(state->mutex());
        lua_State* L = state->L();
        const int top = lua_gettop(L);
        lua_rawgeti(L, LUA_REGISTRYINDEX, ref);
        lua_pushnumber(L, t);
        try {
            state->call(1, 2, state->callBudget());
        } catch (const ScriptError& e) {
            throw ScriptError(e.file(), e.line(), prefix + e.message());
        }
        sph::ObstaclePose pose;
        const auto displacement = readTriple(L, top + 1);
        const bool hasVelocity = lua_type(L, top + 2) != LUA_TNIL;
        const auto velocity = hasVelocity ? readTriple(L, top + 2) : std::optional<glm::vec3>();
        std::string error;
        if (!displacement)
            error = "expected the displacement {dx, dy, dz} (3 finite numbers) as the first result, got " +
                    describe(L, top + 1);
        else if (hasVelocity && !velocity)
            error = "expected the velocity {vx, vy, vz} (3 finite numbers) as the second result, got " +
                    describe(L, top + 2);
        lua_settop(L, top);
        if (!error.empty()) throw ScriptError(chunk, line, prefix + error);
        pose.position = *displacement;  // the solver adds the declared centre (sph::ObstaclePose)
        if (hasVelocity) {
            pose.velocity = *velocity;
            pose.hasVelocity = true;
        }
        return pose;
    };
}

}  // namespace sph::script
