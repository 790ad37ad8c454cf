#pragma once
// Internal to scene/: how keys, ranges and values are written in messages, in the TOML
// writer and in the key reference, and the "did you mean" suggestions. Not an API.
#include <cstddef>
#include <string>
#include <string_view>

#include "scene/keys.hpp"

namespace roughgas::scene_detail {

// Shortest text that reads back bit-identically ("0.1", "1e+12", "nan").
std::string format_double(double x);
// A TOML float literal that reads back bit-identically ("1.0", not "1").
std::string toml_double(double x);
// A key's value as TOML text (seeds above int64 as a decimal string).
std::string toml_value(const KeyValue& v);
// User text echoed in a message: bounded and quoted so the line stays readable.
std::string quote_text(std::string_view s);

// "0 <= r <= 1", "N >= 2"; full = also the sanity upper bound that is normally hidden.
std::string range_text(const KeySpec& k, bool full = false);
// What the key expects, for "missing" and "wrong type" messages.
std::string expectation(const KeySpec& k);

std::string_view parent_of(std::string_view key);
std::string_view leaf_of(std::string_view key);

// Lower case without '_', '-' and ' ', for comparing what users type.
std::string normalized(std::string_view s);
// Edit distance with adjacent transpositions (optimal string alignment).
std::size_t levenshtein(std::string_view a, std::string_view b);
// " (did you mean X?)" or " (valid keys in [T]: ...)" / " (valid tables: ...)".
std::string suggestion(std::string_view unknown, bool want_table);

}  // namespace roughgas::scene_detail
