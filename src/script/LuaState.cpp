#include "LuaState.h"

#include <lua.hpp>

#include <algorithm>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace sph::script {

namespace {

constexpr int kMaxIncludeDepth = 32;

int hookCount(long long budget) {
    return static_cast<int>(std::clamp<long long>(budget, 1, INT_MAX));
}

// How Lua shows a file chunk name in messages (luaO_chunkid): in full when it fits in
// LUA_IDSIZE, else "..." and its tail.
std::string shortChunkName(const std::string& name) {
    if (name.size() + 2 <= LUA_IDSIZE) return name;
    const std::size_t keep = LUA_IDSIZE - 4;
    return "..." + name.substr(name.size() - keep);
}

// Parses "<digits>:" at pos; returns the line, or 0.
int lineAt(const std::string& s, std::size_t pos, std::size_t& after) {
    std::size_t i = pos;
    int line = 0;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9' && line < 100000000) line = line * 10 + (s[i++] - '0');
    if (i == pos || i >= s.size() || s[i] != ':') return 0;
    after = i + 1;
    if (after < s.size() && s[after] == ' ') ++after;
    return line;
}

bool readFile(const std::string& path, std::string& text) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    std::ostringstream ss;
    ss << in.rdbuf();
    text = ss.str();
    return !in.bad();
}

void copyTruncated(char* dst, std::size_t size, const std::string& src) {
    std::snprintf(dst, size, "%s", src.c_str());
}

}  // namespace

LuaState::LuaState(LuaLimits limits) : limits_(limits) {
    L_ = lua_newstate(&LuaState::allocate, this);
    if (!L_) throw ScriptError("", 0, "cannot create a Lua state (out of memory)");
    *static_cast<LuaState**>(lua_getextraspace(L_)) = this;
    // An error outside any protected call is a bug here (every script runs under lua_pcall);
    // say what it was before Lua aborts.
    lua_atpanic(L_, [](lua_State* L) -> int {
        const char* msg = lua_type(L, -1) == LUA_TSTRING ? lua_tostring(L, -1) : "?";
        std::fprintf(stderr, "sphsim: unprotected Lua error: %s\n", msg);
        return 0;
    });
    openSafeLibraries();
    activeBudget_ = limits_.callInstructions;
    lua_sethook(L_, &LuaState::countHook, LUA_MASKCOUNT, hookCount(activeBudget_));
}

LuaState::~LuaState() {
    // Finalizers (__gc) run in lua_close; the budget keeps a looping one from hanging exit.
    activeBudget_ = limits_.callInstructions;
    lua_sethook(L_, &LuaState::countHook, LUA_MASKCOUNT, hookCount(activeBudget_));
    lua_close(L_);
}

LuaState& LuaState::of(lua_State* L) { return **static_cast<LuaState**>(lua_getextraspace(L)); }

void* LuaState::allocate(void* ud, void* ptr, std::size_t osize, std::size_t nsize) {
    auto* self = static_cast<LuaState*>(ud);
    const std::size_t old = ptr ? osize : 0;  // without ptr, osize is a type tag
    if (nsize == 0) {
        std::free(ptr);
        self->memoryUsed_ -= old;
        return nullptr;
    }
    // Only growth may fail: Lua relies on shrinking always succeeding.
    if (nsize > old && self->capEnabled_ &&
        self->memoryUsed_ - old + nsize > self->limits_.memoryBytes) return nullptr;
    void* p = std::realloc(ptr, nsize);
    if (!p) return nullptr;
    self->memoryUsed_ = self->memoryUsed_ - old + nsize;
    return p;
}

void LuaState::countHook(lua_State* L, lua_Debug* ar) {
    LuaState& self = of(L);
    lua_getinfo(L, "Sl", ar);
    // From now on every instruction fails, so a script cannot catch the error with pcall and
    // carry on with a fresh budget.
    lua_sethook(L, &LuaState::countHook, LUA_MASKCOUNT, 1);
    lua_pushfstring(L, "%s:%d: instruction limit of %I exceeded (runaway loop?)", ar->short_src,
                    ar->currentline, static_cast<lua_Integer>(self.activeBudget_));
    lua_error(L);
}

int LuaState::messageHandler(lua_State* L) {
    LuaState& self = of(L);
    if (!self.errorPlaceCaptured_) {
        lua_Debug ar;
        for (int level = 1; lua_getstack(L, level, &ar); ++level) {
            lua_getinfo(L, "Sl", &ar);
            if (ar.currentline <= 0) continue;
            const char* src = ar.source && ar.source[0] == '@' ? ar.source + 1 : ar.short_src;
            std::snprintf(self.errorSource_, sizeof self.errorSource_, "%s", src);
            self.errorLine_ = ar.currentline;
            self.errorPlaceCaptured_ = true;
            break;
        }
    }
    const int t = lua_type(L, 1);
    if (t != LUA_TSTRING && t != LUA_TNUMBER) {
        if (luaL_callmeta(L, 1, "__tostring") && lua_type(L, -1) == LUA_TSTRING) return 1;
        lua_pushfstring(L, "error object is a %s value", luaL_typename(L, 1));
    }
    return 1;
}

int LuaState::textOnlyLoad(lua_State* L) {
    // load(chunk [, chunkname [, mode [, env]]]) with the mode forced to "t".
    const int n = lua_gettop(L);
    lua_pushvalue(L, lua_upvalueindex(1));
    lua_pushvalue(L, 1);
    if (n >= 2) lua_pushvalue(L, 2);
    else lua_pushnil(L);
    lua_pushliteral(L, "t");
    int nargs = 3;
    if (n >= 4) {
        lua_pushvalue(L, 4);
        nargs = 4;
    }
    lua_call(L, nargs, LUA_MULTRET);
    return lua_gettop(L) - n;
}

void LuaState::openSafeLibraries() {
    lua_State* L = L_;
    const luaL_Reg libs[] = {
        {LUA_GNAME, luaopen_base},       {LUA_STRLIBNAME, luaopen_string},
        {LUA_TABLIBNAME, luaopen_table}, {LUA_MATHLIBNAME, luaopen_math},
        {LUA_UTF8LIBNAME, luaopen_utf8},
    };
    for (const auto& lib : libs) {
        luaL_requiref(L, lib.name, lib.func, 1);
        lua_pop(L, 1);
    }

    // os: only the clock functions; the full table stays out of the script's reach.
    luaL_requiref(L, LUA_OSLIBNAME, luaopen_os, 0);
    lua_createtable(L, 0, 3);
    for (const char* name : {"clock", "time", "date"}) {
        lua_getfield(L, -2, name);
        lua_setfield(L, -2, name);
    }
    lua_setglobal(L, LUA_OSLIBNAME);
    lua_pop(L, 1);

    for (const char* name : {"dofile", "loadfile"}) {
        lua_pushnil(L);
        lua_setglobal(L, name);
    }
    lua_getglobal(L, LUA_STRLIBNAME);
    lua_pushnil(L);
    lua_setfield(L, -2, "dump");
    lua_pop(L, 1);

    lua_getglobal(L, "load");
    lua_pushcclosure(L, &LuaState::textOnlyLoad, 1);
    lua_setglobal(L, "load");

    lua_pushcfunction(L, &LuaState::include);
    lua_setglobal(L, "include");
}

const LuaState::Chunk& LuaState::addChunk(const std::string& name, std::string text) {
    // Lua's own file loader skips a UTF-8 byte order mark and a first line starting with '#';
    // do the same, keeping the line numbers.
    if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);
    if (!text.empty() && text[0] == '#') text.erase(0, std::min(text.find('\n'), text.size()));
    for (auto& c : chunks_)
        if (c.name == name) {
            c.text = std::move(text);
            return c;
        }
    chunks_.push_back({name, std::move(text)});
    return chunks_.back();
}

void LuaState::recordFile(const std::string& path) {
    if (std::find(files_.begin(), files_.end(), path) == files_.end()) files_.push_back(path);
}

const std::string* LuaState::sourceText(std::string_view chunk) const {
    for (const auto& c : chunks_)
        if (c.name == chunk) return &c.text;
    return nullptr;
}

void LuaState::runFile(const std::string& path) {
    recordFile(path);
    std::string text;
    if (!readFile(path, text)) throw ScriptError(path, 0, "cannot read the scene file");
    run(text, path);
}

void LuaState::runString(const std::string& source, const std::string& chunkname) {
    run(source, chunkname);
}

void LuaState::run(const std::string& text, const std::string& chunkname) {
    mainChunk_ = chunkname;
    const Chunk& chunk = addChunk(chunkname, text);
    const std::string source = "@" + chunkname;
    const int status =
        luaL_loadbufferx(L_, chunk.text.data(), chunk.text.size(), source.c_str(), "t");
    if (status != LUA_OK) throw errorFromStack(status);
    includeStack_.assign(1, chunkname);
    try {
        call(0, 0, limits_.loadInstructions);
    } catch (...) {
        includeStack_.clear();
        throw;
    }
    includeStack_.clear();
}

int LuaState::call(int nargs, int nresults, long long instructionBudget) {
    lua_State* L = L_;
    const int base = lua_gettop(L) - nargs;  // the function
    lua_pushcfunction(L, &LuaState::messageHandler);
    lua_insert(L, base);
    errorPlaceCaptured_ = false;
    activeBudget_ = instructionBudget;
    lua_sethook(L, &LuaState::countHook, LUA_MASKCOUNT, hookCount(instructionBudget));
    const int status = lua_pcall(L, nargs, nresults, base);
    // Code that runs outside any call (finalizers) gets the small budget.
    activeBudget_ = limits_.callInstructions;
    lua_sethook(L, &LuaState::countHook, LUA_MASKCOUNT, hookCount(activeBudget_));
    if (status != LUA_OK) {
        ScriptError error = errorFromStack(status);
        lua_settop(L, base - 1);
        throw error;
    }
    lua_remove(L, base);
    return lua_gettop(L) - (base - 1);
}

int LuaState::include(lua_State* L) {
    LuaState& self = of(L);
    const int base = lua_gettop(L);
    char error[1024] = "";
    int status = LUA_OK;
    {
        std::string path;
        if (lua_type(L, 1) != LUA_TSTRING) {
            copyTruncated(error, sizeof error, "include() expects a file name");
        } else if (!self.loading_ || self.includeStack_.empty()) {
            copyTruncated(error, sizeof error, "include() can only be used while the scene loads");
        } else {
            std::filesystem::path p(lua_tostring(L, 1));
            if (p.is_relative())
                p = std::filesystem::path(self.includeStack_.back()).parent_path() / p;
            path = p.lexically_normal().string();
            std::string text;
            if (std::find(self.includeStack_.begin(), self.includeStack_.end(), path) !=
                self.includeStack_.end()) {
                std::string cycle;
                for (const auto& f : self.includeStack_) cycle += f + " -> ";
                copyTruncated(error, sizeof error, "include cycle: " + cycle + path);
            } else if (self.includeStack_.size() >= kMaxIncludeDepth) {
                copyTruncated(error, sizeof error, "includes nested too deep");
            } else {
                self.recordFile(path);
                if (!readFile(path, text)) {
                    copyTruncated(error, sizeof error, "include(): cannot read '" + path + "'");
                } else {
                    const Chunk& chunk = self.addChunk(path, std::move(text));
                    const std::string source = "@" + path;
                    status = luaL_loadbufferx(L, chunk.text.data(), chunk.text.size(),
                                              source.c_str(), "t");
                    if (status == LUA_OK) self.includeStack_.push_back(path);
                }
            }
        }
    }
    // No C++ object is alive below this point, so Lua's longjmp may unwind through here.
    if (error[0]) return luaL_error(L, "%s", error);
    if (status != LUA_OK) return lua_error(L);  // the syntax error, already located

    lua_pushcfunction(L, &LuaState::messageHandler);
    lua_insert(L, -2);
    const int handler = lua_gettop(L) - 1;
    status = lua_pcall(L, 0, LUA_MULTRET, handler);
    self.includeStack_.pop_back();
    if (status != LUA_OK) return lua_error(L);
    lua_remove(L, handler);
    return lua_gettop(L) - base;
}

ScriptError LuaState::parseError(const std::string& msg) const {
    // Known chunks first: their names may contain ':' or be shortened by Lua.
    for (auto it = chunks_.rbegin(); it != chunks_.rend(); ++it) {
        for (const std::string& shown : {it->name, shortChunkName(it->name)}) {
            if (msg.size() <= shown.size() || msg.compare(0, shown.size(), shown) != 0 ||
                msg[shown.size()] != ':')
                continue;
            std::size_t after = 0;
            if (const int line = lineAt(msg, shown.size() + 1, after))
                return ScriptError(it->name, line, msg.substr(after));
        }
    }
    // Other chunks (text given to load()): "name:line: message".
    for (std::size_t colon = msg.find(':'); colon != std::string::npos;
         colon = msg.find(':', colon + 1)) {
        std::size_t after = 0;
        if (const int line = lineAt(msg, colon + 1, after))
            return ScriptError(msg.substr(0, colon), line, msg.substr(after));
    }
    return ScriptError("", 0, msg);
}

ScriptError LuaState::errorFromStack(int status) {
    std::string msg = "(error object is not a string)";
    if (lua_type(L_, -1) == LUA_TSTRING || lua_type(L_, -1) == LUA_TNUMBER) msg = lua_tostring(L_, -1);
    lua_pop(L_, 1);
    const std::string& current = includeStack_.empty() ? mainChunk_ : includeStack_.back();
    // A memory error is raised without a handler call, so it has no place; an include
    // re-raises it as a plain error with the same text.
    if (status == LUA_ERRMEM || msg == "not enough memory")
        return ScriptError(current, 0,
                           "memory limit of " + std::to_string(limits_.memoryBytes >> 20) +
                               " MiB exceeded");
    ScriptError e = parseError(msg);
    if (!e.file().empty()) return e;
    if (errorPlaceCaptured_) {
        ScriptError placed = parseError(std::string(errorSource_) + ":" +
                                        std::to_string(errorLine_) + ": " + msg);
        return placed;
    }
    return ScriptError(current, 0, msg);
}

}  // namespace sph::script
