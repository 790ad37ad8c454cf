#pragma once
// Internal to scene/: toml++ behind a lexical guard.
//
// toml++ 3.3 reaches __builtin_unreachable() (undefined behaviour) when it
// asks whether some non-ASCII characters are whitespace (marzer/tomlplusplus #190, #295).
// It asks outside strings, inside quoted keys, after backslashes in """ strings and more,
// all found by scene/fuzz_scene.cpp. No scene value needs non-ASCII text, so a scene is ASCII
// outside comments (which toml++ reads safely) and is checked for that before toml++ sees
// it. The scanner only has to find comments: it follows strings so '#' in "..." is no
// comment.
#include <string>
#include <string_view>

#include <toml++/toml.h>

namespace roughgas::scene_detail {

// Throws InputError "SOURCE:LINE:COL: TOML syntax error: ..." on invalid UTF-8 or on
// non-ASCII text outside a comment.
void guard_toml(std::string_view text, const std::string& source);
// guard_toml, then toml++; a syntax error becomes InputError with line and column.
toml::table parse_toml(std::string_view text, const std::string& source);
// Invalid UTF-8 (a file name is just bytes) replaced by U+FFFD, so JSON writers do not throw.
std::string utf8_or_replacement(std::string_view s);

}  // namespace roughgas::scene_detail
