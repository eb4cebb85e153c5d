#include "LuaValue.h"

#include <lua.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "LuaState.h"
#include "ScriptError.h"

namespace sph::script {

namespace {

// Registry key of the weak table: constructed table -> {kind, line, source}.
const char kMarksKey = 0;
constexpr int kMaxDepth = 32;

bool isIdentChar(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

// Pushes the marks table, creating it on first use.
void pushMarks(lua_State* L) {
    if (lua_rawgetp(L, LUA_REGISTRYINDEX, &kMarksKey) == LUA_TTABLE) return;
    lua_pop(L, 1);
    lua_newtable(L);
    lua_createtable(L, 0, 1);
    lua_pushliteral(L, "k");
    lua_setfield(L, -2, "__mode");
    lua_setmetatable(L, -2);
    lua_pushvalue(L, -1);
    lua_rawsetp(L, LUA_REGISTRYINDEX, &kMarksKey);
}

struct Reader {
    LuaState& state;
    lua_State* L;

    int keyLine(const std::string& chunk, int from, const std::string& key) const {
        const std::string* text = state.sourceText(chunk);
        return text && from > 0 ? findKeyLine(*text, from, key) : 0;
    }

    LuaValue read(int index, const std::string& chunk, int line, int depth) {
        index = lua_absindex(L, index);
        LuaValue v;
        v.chunk = chunk;
        v.line = line;
        switch (lua_type(L, index)) {
        case LUA_TNIL: v.type = LuaValue::Type::Nil; break;
        case LUA_TBOOLEAN:
            v.type = LuaValue::Type::Boolean;
            v.boolean = lua_toboolean(L, index) != 0;
            break;
        case LUA_TNUMBER:
            v.type = LuaValue::Type::Number;
            v.number = lua_tonumber(L, index);
            break;
        case LUA_TSTRING: {
            std::size_t len = 0;
            const char* s = lua_tolstring(L, index, &len);
            v.type = LuaValue::Type::String;
            v.text.assign(s, len);
            break;
        }
        case LUA_TFUNCTION: {
            v.type = LuaValue::Type::Function;
            lua_Debug ar;
            lua_pushvalue(L, index);
            lua_getinfo(L, ">S", &ar);
            if (ar.source && ar.source[0] == '@') v.chunk = ar.source + 1;
            if (ar.linedefined > 0) v.line = ar.linedefined;
            lua_pushvalue(L, index);
            v.functionRef = luaL_ref(L, LUA_REGISTRYINDEX);
            break;
        }
        case LUA_TTABLE: readTable(index, v, depth); break;
        default:
            v.type = LuaValue::Type::Other;
            v.text = lua_typename(L, lua_type(L, index));
            break;
        }
        return v;
    }

    void readTable(int index, LuaValue& v, int depth) {
        v.type = LuaValue::Type::Table;
        // Each level keeps a key and a value on the Lua stack.
        if (depth > kMaxDepth || !lua_checkstack(L, 8))
            throw ScriptError(v.chunk, v.line, "tables nested too deep (a table containing itself?)");

        pushMarks(L);
        lua_pushvalue(L, index);
        if (lua_rawget(L, -2) == LUA_TTABLE) {
            lua_rawgeti(L, -1, 1);
            if (const char* kind = lua_tostring(L, -1)) v.kind = kind;
            lua_rawgeti(L, -2, 2);
            v.line = static_cast<int>(lua_tointeger(L, -1));
            lua_rawgeti(L, -3, 3);
            if (const char* src = lua_tostring(L, -1)) v.chunk = src[0] == '@' ? src + 1 : src;
            lua_pop(L, 3);
        }
        lua_pop(L, 2);

        std::map<lua_Integer, LuaValue> numbered;
        lua_pushnil(L);
        while (lua_next(L, index) != 0) {
            const int keyType = lua_type(L, -2);
            if (keyType == LUA_TSTRING) {
                std::size_t len = 0;
                const char* s = lua_tolstring(L, -2, &len);
                LuaValue::Field f;
                f.key.assign(s, len);
                f.line = keyLine(v.chunk, v.line, f.key);
                f.value = read(-1, v.chunk, f.line ? f.line : v.line, depth + 1);
                v.fields.push_back(std::move(f));
            } else if (keyType == LUA_TNUMBER && lua_isinteger(L, -2) && lua_tointeger(L, -2) >= 1) {
                numbered.emplace(lua_tointeger(L, -2), read(-1, v.chunk, v.line, depth + 1));
            } else if (v.oddKey.empty()) {
                if (keyType == LUA_TNUMBER) {
                    char buf[64];
                    std::snprintf(buf, sizeof buf, "[%.14g]", lua_tonumber(L, -2));
                    v.oddKey = buf;
                } else {
                    v.oddKey = std::string("[") + lua_typename(L, keyType) + "]";
                }
            }
            lua_pop(L, 1);
        }
        lua_Integer expect = 1;
        for (auto& [k, item] : numbered) {
            if (k != expect) {
                if (v.oddKey.empty()) v.oddKey = std::string("[") + std::to_string(k) + "]";
                break;
            }
            v.items.push_back(std::move(item));
            ++expect;
        }
        std::stable_sort(v.fields.begin(), v.fields.end(), [](const auto& a, const auto& b) {
            const int la = a.line ? a.line : 1 << 30, lb = b.line ? b.line : 1 << 30;
            return la != lb ? la < lb : a.key < b.key;
        });
    }
};

}  // namespace

const LuaValue* LuaValue::find(std::string_view key) const {
    for (const auto& f : fields)
        if (f.key == key) return &f.value;
    return nullptr;
}

int LuaValue::lineOf(std::string_view key) const {
    for (const auto& f : fields)
        if (f.key == key && f.line > 0) return f.line;
    return line;
}

std::string LuaValue::typeName() const {
    switch (type) {
    case Type::Nil: return "nil";
    case Type::Boolean: return "a boolean";
    case Type::Number: return "a number";
    case Type::String: return "a string";
    case Type::Table: return kind.empty() ? "a table" : kind + "{}";
    case Type::Function: return "a function";
    case Type::Other: return "a " + text;
    }
    return "?";
}

LuaValue readLuaValue(LuaState& state, int index, const std::string& parentChunk, int parentLine) {
    Reader reader{state, state.L()};
    return reader.read(index, parentChunk, parentLine, 0);
}

void markLuaTable(lua_State* L, int index, const char* kind) {
    index = lua_absindex(L, index);
    lua_Debug ar;
    int line = 0;
    const char* source = "";
    if (lua_getstack(L, 1, &ar) && lua_getinfo(L, "Sl", &ar)) {
        line = ar.currentline;
        source = ar.source ? ar.source : "";
    }
    pushMarks(L);
    lua_pushvalue(L, index);
    lua_createtable(L, 3, 0);
    lua_pushstring(L, kind);
    lua_rawseti(L, -2, 1);
    lua_pushinteger(L, line);
    lua_rawseti(L, -2, 2);
    lua_pushstring(L, source);
    lua_rawseti(L, -2, 3);
    lua_rawset(L, -3);
    lua_pop(L, 1);
}

int findKeyLine(const std::string& text, int fromLine, std::string_view key) {
    if (key.empty()) return 0;
    int line = 1;
    std::size_t pos = 0;
    while (line < fromLine && pos < text.size()) {
        const std::size_t nl = text.find('\n', pos);
        if (nl == std::string::npos) return 0;
        pos = nl + 1;
        ++line;
    }
    while (pos < text.size()) {
        std::size_t end = text.find('\n', pos);
        if (end == std::string::npos) end = text.size();
        std::string_view l(text.data() + pos, end - pos);
        if (const std::size_t comment = l.find("--"); comment != std::string_view::npos)
            l = l.substr(0, comment);
        for (std::size_t at = l.find(key); at != std::string_view::npos; at = l.find(key, at + 1)) {
            if (at > 0 && isIdentChar(l[at - 1])) continue;
            std::size_t i = at + key.size();
            if (i < l.size() && isIdentChar(l[i])) continue;
            while (i < l.size() && (l[i] == ' ' || l[i] == '\t')) ++i;
            if (i < l.size() && l[i] == '=' && (i + 1 >= l.size() || l[i + 1] != '=')) return line;
        }
        pos = end + 1;
        ++line;
    }
    return 0;
}

}  // namespace sph::script
