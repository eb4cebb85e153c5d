#include "SandboxLib.h"

#include <lua.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "LuaState.h"

namespace sph::script {

namespace {

// The end of the character class at p[i] (as Lua's matcher reads it), or npos if malformed.
std::size_t classEnd(std::string_view p, std::size_t i) {
    if (p[i] == '%') return i + 2 <= p.size() ? i + 2 : std::string_view::npos;
    if (p[i] != '[') return i + 1;
    std::size_t j = i + 1;
    if (j < p.size() && p[j] == '^') ++j;
    do {
        if (j >= p.size()) return std::string_view::npos;
        if (p[j++] == '%' && j < p.size()) ++j;
    } while (j >= p.size() || p[j] != ']');
    return j + 1;
}

bool onlyClosingAfter(std::string_view p, std::size_t i) {
    for (; i < p.size(); ++i)
        if (p[i] != ')') return false;
    return true;
}

}  // namespace

double patternWork(std::size_t n, std::string_view p, bool anchorable, bool plain) {
    const double N = static_cast<double>(n) + 1.0, m = static_cast<double>(p.size()) + 1.0;
    if (plain) return N * m;
    std::size_t i = 0;
    bool anchored = false;
    if (anchorable && !p.empty() && p[0] == '^') {
        anchored = true;
        i = 1;
    }
    double factor = 1.0;
    bool trailingScan = false;
    while (i < p.size()) {
        const char c = p[i];
        if (c == '(' || c == ')') {
            ++i;
            continue;
        }
        if (c == '$' && i + 1 == p.size()) break;
        if (c == '%' && i + 1 < p.size()) {
            const char d = p[i + 1];
            if (d == 'b') {  // %bxy: a scan to the balancing character
                factor *= N;
                i += 4;
                continue;
            }
            if (d == 'f') {  // %f[set]: a frontier, no backtracking
                i += 2;
                if (i < p.size() && p[i] == '[') {
                    const std::size_t e = classEnd(p, i);
                    if (e == std::string_view::npos) break;
                    i = e;
                }
                continue;
            }
            if (d >= '0' && d <= '9') {  // a back-reference compares up to n characters
                factor *= N;
                i += 2;
                continue;
            }
        }
        std::size_t e = classEnd(p, i);
        if (e == std::string_view::npos) break;  // malformed: Lua reports it
        if (e < p.size() && (p[e] == '*' || p[e] == '+' || p[e] == '-')) {
            // Greedy or lazy repetition: every length is tried against the rest of the
            // pattern, unless nothing follows (then it is one scan).
            if (onlyClosingAfter(p, e + 1)) trailingScan = true;
            else factor *= N;
            ++e;
        } else if (e < p.size() && p[e] == '?') {
            factor *= 2.0;
            ++e;
        }
        i = e;
        if (!std::isfinite(factor) || factor > 1e300) return HUGE_VAL;
    }
    const double starts = anchored ? 1.0 : N;
    return starts * factor * m + (trailingScan ? factor * N : 0.0);
}

namespace {

enum class Fn { Find, Match, Gmatch, Gsub };

// Calls the original function (upvalue 1) with all the arguments.
int callOriginal(lua_State* L) {
    const int n = lua_gettop(L);
    lua_pushvalue(L, lua_upvalueindex(1));
    lua_insert(L, 1);
    lua_call(L, n, LUA_MULTRET);
    return lua_gettop(L);
}

template <Fn F>
int boundedPattern(lua_State* L) {
    static constexpr const char* names[] = {"string.find", "string.match", "string.gmatch", "string.gsub"};
    std::size_t n = 0, m = 0;
    luaL_checklstring(L, 1, &n);
    const char* pattern = luaL_checklstring(L, 2, &m);
    const bool plain = F == Fn::Find && lua_toboolean(L, 4);
    const double work = patternWork(n, std::string_view(pattern, m), F != Fn::Gmatch, plain);
    char detail[160];
    std::snprintf(detail, sizeof detail, "a pattern of %zu characters on a subject of %zu", m, n);
    LuaState::checkWork(L, work, names[static_cast<int>(F)], detail);
    return callOriginal(L);
}

int boundedRep(lua_State* L) {
    std::size_t l = 0, lsep = 0;
    luaL_checklstring(L, 1, &l);
    const lua_Integer n = luaL_checkinteger(L, 2);
    luaL_optlstring(L, 3, "", &lsep);
    if (n <= 0 || l + lsep == 0) {  // Lua would loop n times copying nothing
        lua_pushliteral(L, "");
        return 1;
    }
    const double bytes = static_cast<double>(n) * static_cast<double>(l) + static_cast<double>(n - 1) * lsep;
    char detail[160];
    std::snprintf(detail, sizeof detail, "repeating %lld times (%.3g bytes)", static_cast<long long>(n), bytes);
    LuaState::checkWork(L, static_cast<double>(n) + bytes / 64.0, "string.rep", detail);
    return callOriginal(L);
}

int boundedMove(lua_State* L) {
    const lua_Integer f = luaL_checkinteger(L, 2), e = luaL_checkinteger(L, 3);
    const double count = e >= f ? static_cast<double>(e) - static_cast<double>(f) + 1.0 : 0.0;
    char detail[96];
    std::snprintf(detail, sizeof detail, "moving %.3g elements", count);
    LuaState::checkWork(L, count, "table.move", detail);
    return callOriginal(L);
}

int boundedSort(lua_State* L) {
    luaL_checktype(L, 1, LUA_TTABLE);
    const double n = static_cast<double>(luaL_len(L, 1));
    char detail[96];
    std::snprintf(detail, sizeof detail, "sorting %.3g elements", n);
    LuaState::checkWork(L, n * std::log2(n + 2.0), "table.sort", detail);
    return callOriginal(L);
}

int boundedLoad(lua_State* L) {
    if (lua_type(L, 1) == LUA_TSTRING) {
        const double limit = lua_tonumber(L, lua_upvalueindex(2));
        const double size = static_cast<double>(lua_rawlen(L, 1));
        if (size > limit)
            return luaL_error(L, "load(): a chunk of %f MiB is over the limit of %f MiB", size / 1048576.0,
                              limit / 1048576.0);
        LuaState::checkWork(L, 0.0, "load", "");
    }
    return callOriginal(L);
}

void wrap(lua_State* L, const char* lib, const char* name, lua_CFunction fn) {
    lua_getglobal(L, lib);
    lua_getfield(L, -1, name);
    lua_pushcclosure(L, fn, 1);
    lua_setfield(L, -2, name);
    lua_pop(L, 1);
}

}  // namespace

void installBoundedFunctions(lua_State* L, std::size_t maxLoadBytes) {
    wrap(L, LUA_STRLIBNAME, "find", &boundedPattern<Fn::Find>);
    wrap(L, LUA_STRLIBNAME, "match", &boundedPattern<Fn::Match>);
    wrap(L, LUA_STRLIBNAME, "gmatch", &boundedPattern<Fn::Gmatch>);
    wrap(L, LUA_STRLIBNAME, "gsub", &boundedPattern<Fn::Gsub>);
    wrap(L, LUA_STRLIBNAME, "rep", &boundedRep);
    wrap(L, LUA_TABLIBNAME, "move", &boundedMove);
    wrap(L, LUA_TABLIBNAME, "sort", &boundedSort);
    lua_getglobal(L, "load");
    lua_pushnumber(L, static_cast<double>(maxLoadBytes));
    lua_pushcclosure(L, &boundedLoad, 2);
    lua_setglobal(L, "load");
}

}  // namespace sph::script
