// Bounded versions of the library functions that run in C for a long time without executing
// a Lua instruction, so the instruction hook alone cannot stop them.
//
// string.find, match, gmatch and gsub: Lua's matcher backtracks, and a short pattern can take
// exponential time (string.find(("a"):rep(30), ("a?"):rep(30) .. ("a"):rep(30))). Before the
// original function runs, the wrapper bounds the work from the pattern's shape (patternWork)
// and refuses the call when that bound exceeds the instruction budget of the running entry
// point (the scene load or one motion call), naming the function and the file and line.
// string.rep (an empty string repeated 1e18 times loops 1e18 times), table.move, table.sort
// and load (huge text) are bounded the same way by their element or byte counts. Every wrapper
// also checks the entry point's wall-clock limit.
#pragma once

#include <cstddef>
#include <string_view>

struct lua_State;

namespace sph::script {

// The worst-case number of matcher steps of one call on a subject of n bytes. Each item with
// a backtracking quantifier (*, +, - not at the pattern's end), %b and back-references (%1..%9)
// multiply it by n + 1, each ? by 2; an unanchored pattern tries n + 1 start positions. plain:
// string.find's plain search (n x pattern length).
double patternWork(std::size_t n, std::string_view pattern, bool anchorable, bool plain = false);

// Replaces those functions in the state's string and table libraries and its load().
// maxLoadBytes bounds the text given to load().
void installBoundedFunctions(lua_State* L, std::size_t maxLoadBytes);

}  // namespace sph::script
