#include "scene/toml_guard.hpp"

#include <algorithm>
#include <cstddef>

#include "scene/input_error.hpp"

namespace roughgas::scene_detail {
namespace {

[[noreturn]] void fail_lexical(const std::string& source, std::size_t line, std::size_t col,
                               const std::string& what) {
  throw InputError(source + ":" + std::to_string(line) + ":" + std::to_string(col) +
                   ": TOML syntax error: " + what);
}

// Length of the UTF-8 sequence at s[i] (1 for ASCII), 0 if it is not valid UTF-8.
std::size_t utf8_length(std::string_view s, std::size_t i, char32_t& cp) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[i + k]); };
  const unsigned char c = b(0);
  const std::size_t n = c < 0x80           ? 1
                        : (c >> 5) == 0x6  ? 2
                        : (c >> 4) == 0xe  ? 3
                        : (c >> 3) == 0x1e ? 4
                                           : 0;
  if (n == 0 || i + n > s.size()) return 0;
  cp = n == 1 ? c : n == 2 ? (c & 0x1f) : n == 3 ? (c & 0x0f) : (c & 0x07);
  for (std::size_t k = 1; k < n; ++k) {
    if ((b(k) & 0xc0) != 0x80) return 0;
    cp = (cp << 6) | (b(k) & 0x3f);
  }
  constexpr char32_t kMin[] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < kMin[n] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return 0;
  return n;
}

std::string codepoint_text(char32_t cp) {
  constexpr char kHex[] = "0123456789ABCDEF";
  std::string h;
  for (int shift = 20; shift >= 0; shift -= 4)
    if ((cp >> shift) != 0 || shift < 16) h += kHex[(cp >> shift) & 0xf];
  return "U+" + h;
}

}  // namespace

void guard_toml(std::string_view s, const std::string& source) {
  enum class State { normal, comment, basic, literal, ml_basic, ml_literal };
  State state = State::normal;
  std::size_t line = 1, col = 1;
  // toml++ descends once per part of a dotted key or table header and per nesting level of
  // arrays and inline tables: tens of thousands of them overflow the stack (a segfault), so
  // they are counted here first. No scene needs more than a few.
  std::size_t dots = 0, depth = 0;
  constexpr std::size_t kMaxParts = 64, kMaxDepth = 64;
  auto run_of = [&](std::size_t i, char q) {
    std::size_t n = 0;
    while (i + n < s.size() && s[i + n] == q) ++n;
    return n;
  };
  for (std::size_t i = 0; i < s.size();) {
    char32_t cp = 0;
    const std::size_t len = utf8_length(s, i, cp);
    if (len == 0) fail_lexical(source, line, col, "not valid UTF-8 (a scene file is UTF-8 text)");
    if (len > 1 && state != State::comment) {
      fail_lexical(source, line, col,
                   "non-ASCII character " + codepoint_text(cp) +
                       " outside a comment (scenes are ASCII apart from comments)");
    }
    const char c = s[i];
    std::size_t step = len;
    if (c == '\n') {
      if (state != State::ml_basic && state != State::ml_literal) state = State::normal;
      dots = 0;
      ++line;
      col = 1;
      ++i;
      continue;
    }
    switch (state) {
      case State::normal:
        if (c == '.') {
          if (++dots >= kMaxParts)
            fail_lexical(source, line, col,
                         "a dotted key or table header of more than " + std::to_string(kMaxParts) +
                             " parts");
        } else if (c == '=' || c == ',' || c == '{' || c == '}' || c == '[' || c == ']') {
          dots = 0;
          if (c == '{' || c == '[') {
            if (++depth > kMaxDepth)
              fail_lexical(source, line, col,
                           "brackets nested more than " + std::to_string(kMaxDepth) + " deep");
          } else if ((c == '}' || c == ']') && depth > 0) {
            --depth;
          }
        }
        if (c == '#') {
          state = State::comment;
        } else if (c == '"' || c == '\'') {
          const bool ml = run_of(i, c) >= 3;
          state = c == '"' ? (ml ? State::ml_basic : State::basic)
                           : (ml ? State::ml_literal : State::literal);
          step = ml ? 3 : 1;
        }
        break;
      case State::comment:
        break;
      case State::basic:
      case State::ml_basic:
        if (c == '\\' && i + 1 < s.size() && s[i + 1] != '\n' &&
            static_cast<unsigned char>(s[i + 1]) < 0x80) {
          step = 2;  // an escaped quote does not end the string (non-ASCII is refused above)
        } else if (c == '"' && state == State::basic) {
          state = State::normal;
        } else if (c == '"' && run_of(i, '"') >= 3) {
          step = std::min<std::size_t>(run_of(i, '"'), 5);  // """" ends with a quote inside
          state = State::normal;
        }
        break;
      case State::literal:
        if (c == '\'') state = State::normal;
        break;
      case State::ml_literal:
        if (c == '\'' && run_of(i, '\'') >= 3) {
          step = std::min<std::size_t>(run_of(i, '\''), 5);
          state = State::normal;
        }
        break;
    }
    i += step;
    col += step;
  }
}

// Invalid UTF-8 (a file name is just bytes) replaced by U+FFFD, so JSON writers do not throw.
std::string utf8_or_replacement(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    char32_t cp = 0;
    const std::size_t n = utf8_length(s, i, cp);
    if (n == 0) {
      out += "\xEF\xBF\xBD";
      ++i;
    } else {
      out += s.substr(i, n);
      i += n;
    }
  }
  return out;
}

namespace {

// toml++'s description, except that of a key defined twice, whose key it garbles (a quoted
// "N" comes out as '"N"N" '): that one names the key as the source line spells it.
std::string parse_error_text(std::string_view text, const toml::parse_error& e) {
  std::string d(e.description());
  const std::string_view marker = "cannot redefine existing ";
  const auto at = d.find(marker);
  if (at == std::string::npos) return d;
  const auto quote = d.find('\'', at);
  std::string type =
      d.substr(at + marker.size(),
               quote == std::string::npos ? std::string::npos : quote - at - marker.size());
  while (!type.empty() && type.back() == ' ') type.pop_back();
  std::string_view line = text;
  for (std::size_t k = 1; k < e.source().begin.line && !line.empty(); ++k) {
    const auto nl = line.find('\n');
    line = nl == std::string_view::npos ? std::string_view{} : line.substr(nl + 1);
  }
  line = line.substr(0, line.find('\n'));
  if (const auto eq = line.find('='); eq != std::string_view::npos) line = line.substr(0, eq);
  while (!line.empty() && (line.front() == ' ' || line.front() == '\t')) line.remove_prefix(1);
  while (!line.empty() && (line.back() == ' ' || line.back() == '\t' || line.back() == '\r'))
    line.remove_suffix(1);
  return d.substr(0, at) + std::string(line.substr(0, 200)) + " is defined twice (already " +
         (type.empty() ? std::string("defined") : "a " + type) + ")";
}

}  // namespace

toml::table parse_toml(std::string_view text, const std::string& source) {
  guard_toml(text, source);
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw InputError(source + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) +
                     ": TOML syntax error: " + parse_error_text(text, e));
  }
}

}  // namespace roughgas::scene_detail
