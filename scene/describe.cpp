#include "scene/describe.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

namespace roughgas::scene_detail {
namespace {

using enum KeyType;

}  // namespace

std::string format_double(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  std::array<char, 64> buf{};
  auto res = std::to_chars(buf.data(), buf.data() + buf.size(), x);
  return std::string(buf.data(), res.ptr);
}

std::string toml_double(double x) {
  std::string s = format_double(x);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string quote_text(std::string_view s) {
  constexpr std::size_t kMax = 60;
  std::string out = "\"";
  out += s.substr(0, kMax);
  if (s.size() > kMax) out += "...";
  out += '"';
  return out;
}

namespace {

std::string bound_text(double v, KeyType type) {
  if (type == integer || type == seed) {
    if (v == kSeedMax) return "18446744073709551615";
    return std::to_string(static_cast<long long>(v));
  }
  return format_double(v);
}

}  // namespace

std::string range_text(const KeySpec& k, bool full) {
  const std::string name(k.leaf());
  const std::string lo = bound_text(k.min, k.type);
  const std::string hi = bound_text(k.max, k.type);
  if (k.show_max || full)
    return lo + (k.min_open ? " < " : " <= ") + name + (k.max_open ? " < " : " <= ") + hi;
  return name + (k.min_open ? " > " : " >= ") + lo;
}

namespace {

std::string type_text(const KeySpec& k) {
  switch (k.type) {
    case integer:
      return "an integer";
    case real:
      return "a number";
    case boolean:
      return "true or false";
    case seed:
      return "an integer";
    case histograms:
      return "an array of histogram names";
    case choice:
      return "a string";
    case targets:
      return "an array of strings KEY=ERROR";
    case path:
      return "a string (a file name)";
    case table:
      return "a table";
  }
  return "?";
}

}  // namespace

std::string expectation(const KeySpec& k) {
  switch (k.type) {
    case integer:
    case real:
    case seed:
      return type_text(k) + " " + range_text(k);
    case histograms:
      return "an array of strings out of \"omega\", \"v\"";
    case choice: {
      std::string allowed;
      for (auto c : k.choices) allowed += (allowed.empty() ? "\"" : ", \"") + std::string(c) + "\"";
      return "one of " + allowed;
    }
    case targets:
      return "an array of strings KEY=ERROR or KEY=ERROR%";
    case path:
      return "a string, a file name relative to the scene file";
    case boolean:
      return "true or false";
    case table:
      return "a table";
  }
  return "?";
}

std::string toml_value(const KeyValue& v) {
  return std::visit(
      [](const auto& x) -> std::string {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, std::int64_t>)
          return std::to_string(x);
        else if constexpr (std::is_same_v<T, double>)
          return toml_double(x);
        else if constexpr (std::is_same_v<T, bool>)
          return x ? "true" : "false";
        else if constexpr (std::is_same_v<T, std::string>) {
          // A TOML basic string: quotes, backslashes and control characters escaped (a path
          // may hold any of them).
          std::string out = "\"";
          for (const char c : x) {
            const auto u = static_cast<unsigned char>(c);
            if (c == '"' || c == '\\') {
              out += '\\';
              out += c;
            } else if (u < 0x20 || u == 0x7f) {
              char buf[8];
              std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(u));
              out += buf;
            } else {
              out += c;
            }
          }
          return out + "\"";
        } else if constexpr (std::is_same_v<T, std::uint64_t>) {
          // TOML integers are int64: larger seeds are written as a decimal string.
          if (x > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
            return "\"" + std::to_string(x) + "\"";
          return std::to_string(x);
        } else {
          std::string s = "[";
          for (std::size_t i = 0; i < x.size(); ++i) s += (i ? ", \"" : "\"") + x[i] + "\"";
          return s + "]";
        }
      },
      v);
}

std::string normalized(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (c == '_' || c == '-' || c == ' ') continue;
    out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return out;
}

// Edit distance with adjacent transpositions (optimal string alignment): "sampels" is one
// typo away from "samples".
std::size_t levenshtein(std::string_view a, std::string_view b) {
  const std::size_t w = b.size() + 1;
  std::vector<std::size_t> d((a.size() + 1) * w);
  for (std::size_t i = 0; i <= a.size(); ++i) d[i * w] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      std::size_t v =
          std::min({d[(i - 1) * w + j] + 1, d[i * w + j - 1] + 1, d[(i - 1) * w + j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        v = std::min(v, d[(i - 2) * w + j - 2] + 1);
      d[i * w + j] = v;
    }
  }
  return d.back();
}

std::string_view parent_of(std::string_view key) {
  const auto dot = key.rfind('.');
  return dot == std::string_view::npos ? std::string_view{} : key.substr(0, dot);
}

std::string_view leaf_of(std::string_view key) {
  return key.substr(key.rfind('.') + 1);
}

namespace {

// Score of `cand` (a key or one of its aliases, as "parent.name") against the unknown key:
// lower is better. A matching leaf in another table costs 2 (N = 5 at top level -> system.N).
std::size_t match_score(std::string_view unknown, std::string_view cand) {
  const std::size_t full = levenshtein(normalized(unknown), normalized(cand));
  const std::size_t leaf = levenshtein(normalized(leaf_of(unknown)), normalized(leaf_of(cand))) +
                           (parent_of(unknown) == parent_of(cand) ? 0 : 2);
  std::size_t score = std::min(full, leaf);
  const std::string ul = normalized(leaf_of(unknown)), cl = normalized(leaf_of(cand));
  // A long enough fragment of the name ("area" for area_fraction) is a good hint too.
  if (ul.size() >= 3 && cl.find(ul) != std::string::npos)
    score = std::min<std::size_t>(score, parent_of(unknown) == parent_of(cand) ? 1 : 2);
  return score;
}

}  // namespace

std::string suggestion(std::string_view unknown, bool want_table) {
  const KeySpec* best = nullptr;
  std::size_t best_score = std::numeric_limits<std::size_t>::max();
  if (unknown.size() <= 80) {  // longer is no typo; keeps the work bounded
    for (const auto& k : scene_keys()) {
      if (want_table && k.type != table) continue;
      auto consider = [&](std::string_view cand) {
        const std::size_t s = match_score(unknown, cand);
        if (s < best_score) best_score = s, best = &k;
      };
      consider(k.key);
      std::string_view rest = k.aliases;
      while (!rest.empty()) {
        const auto sp = rest.find(' ');
        const std::string_view alias = rest.substr(0, sp);
        std::string cand(parent_of(k.key));
        cand += (cand.empty() ? "" : ".") + std::string(alias);
        consider(cand);
        rest = sp == std::string_view::npos ? std::string_view{} : rest.substr(sp + 1);
      }
    }
  }
  const std::size_t leaf_len = normalized(leaf_of(unknown)).size();
  if (best && best_score <= std::max<std::size_t>(2, leaf_len / 3)) {
    if (best->type == table) return " (did you mean [" + std::string(best->key) + "]?)";
    return " (did you mean " + std::string(best->key) + "?)";
  }
  // Nothing close: list what the enclosing table allows.
  const std::string_view parent = parent_of(unknown);
  std::string list;
  for (const auto& k : scene_keys()) {
    if (parent_of(k.key) != parent || (parent.empty() && k.type != table)) continue;
    list += (list.empty() ? "" : ", ") + std::string(k.leaf());
  }
  if (list.empty()) return "";
  if (parent.empty()) return " (valid tables: " + list + ")";
  return " (valid keys in [" + std::string(parent) + "]: " + list + ")";
}

}  // namespace roughgas::scene_detail
