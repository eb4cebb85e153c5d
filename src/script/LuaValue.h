// A Lua value copied into plain C++ data, with the place in the scene file it came from.
//
// The scene table is read once, after the scene file has run, into this tree. Checking it is
// then ordinary C++ that may throw: no Lua error (a longjmp) can cross C++ frames, and no
// metamethod of the script runs while the scene is read, because the copy uses raw access only.
#pragma once

#include <string>
#include <string_view>
#include <vector>

struct lua_State;

namespace sph::script {

class LuaState;

struct LuaValue {
    enum class Type { Nil, Boolean, Number, String, Table, Function, Other };
    struct Field;

    Type type = Type::Nil;
    bool boolean = false;
    double number = 0.0;
    std::string text;  // String: the text; Other: Lua's name of the type

    // Table
    std::vector<Field> fields;    // string keys, in the order they appear in the source
    std::vector<LuaValue> items;  // the sequence t[1..n]
    std::string oddKey;           // a key that is neither a name nor in the sequence, "" if none
    std::string kind;             // the constructor that made it (block, box, plane, scene) or ""

    // Function: a registry reference that keeps it alive for the state's lifetime.
    int functionRef = -1;

    // Where the value was made: the constructor's call, the line of its key in the parent
    // table, or for a function the line where it is defined. line 0: unknown.
    std::string chunk;
    int line = 0;

    const LuaValue* find(std::string_view key) const;
    int lineOf(std::string_view key) const;  // the key's line, else the table's own line
    std::string typeName() const;            // "a number", "a table", ... for messages
};

struct LuaValue::Field {
    std::string key;
    LuaValue value;
    int line = 0;
};

// Copies the value at index (a table is copied deeply, up to a nesting limit). parentChunk and
// parentLine place values that carry no place of their own. Must run with the state's memory
// cap lifted and its collector stopped, outside any Lua call (see SceneLoader).
LuaValue readLuaValue(LuaState& state, int index, const std::string& parentChunk, int parentLine);

// Records that the table at index was made by the constructor `kind`, called from the Lua code
// one level up. For C functions called from Lua; raises only on memory errors.
void markLuaTable(lua_State* L, int index, const char* kind);

// The line of "key =" at or after fromLine in text (1-based), or 0. Lets a message point at the
// offending key rather than at the constructor that contains it.
int findKeyLine(const std::string& text, int fromLine, std::string_view key);

}  // namespace sph::script
