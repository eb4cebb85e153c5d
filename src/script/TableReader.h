// Reading a table of the scene with checks and messages that name the key and its line.
//
// A TableReader first rejects keys it does not know (with a suggestion for a likely typo), then
// hands out typed values; every accessor throws ScriptError at the key's line when the value has
// the wrong type, so the scene builder states only what it expects.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "LuaValue.h"

namespace sph::script {

// " (did you mean 'x'?)" for the candidate closest to word, or "" if none is close.
std::string didYouMean(std::string_view word, const std::vector<std::string_view>& candidates);

// Throws ScriptError at the value's place.
[[noreturn]] void failAt(const LuaValue& value, const std::string& message);

class TableReader {
public:
    // context names the table in messages ("render.camera", "block"). Throws if value is not a
    // table, or has a key not in allowed, or list items / odd keys when allowItems is false.
    TableReader(const LuaValue& value, std::string context, std::vector<std::string_view> allowed,
                bool allowItems = false);

    const LuaValue& value() const { return table_; }
    const std::string& context() const { return context_; }
    bool has(std::string_view key) const;
    const LuaValue* get(std::string_view key) const;  // null when absent (or nil)

    std::optional<double> number(std::string_view key) const;     // finite
    std::optional<long long> integer(std::string_view key) const;  // whole number
    std::optional<bool> boolean(std::string_view key) const;
    std::optional<std::string> string(std::string_view key) const;
    std::optional<glm::vec3> vec3(std::string_view key) const;  // {x, y, z}
    std::optional<std::vector<double>> numbers(std::string_view key, std::size_t n) const;
    const LuaValue* function(std::string_view key) const;
    const LuaValue* table(std::string_view key) const;

    // The values of a list key: a table of items, each a table (made by itemKind{} if the
    // scene used a constructor); a single itemKind{} table is accepted as a list of one.
    std::vector<const LuaValue*> list(std::string_view key, const std::string& itemKind) const;
    // The same for a list whose items may be made by any of kinds; a plain table (no
    // constructor) is accepted too and stands for the first kind.
    std::vector<const LuaValue*> list(std::string_view key, const std::vector<std::string_view>& kinds) const;

    // Sub-reader for a table-valued key, named context in messages ("context.key" if empty).
    std::optional<TableReader> sub(std::string_view key, std::vector<std::string_view> allowed,
                                   std::string context = "") const;

    [[noreturn]] void fail(std::string_view key, const std::string& message) const;
    [[noreturn]] void failHere(const std::string& message) const;

private:
    const LuaValue& table_;
    std::string context_;
};

}  // namespace sph::script
