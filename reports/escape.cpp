#include "reports/escape.hpp"

#include <algorithm>
#include <cctype>
#include <string_view>

namespace roughgas::reports {

namespace {
bool control(char c) {
  return static_cast<unsigned char>(c) < 0x20 || c == 0x7f;
}

std::string backslash_escaped(const std::string& s, std::string_view specials) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    if (control(c)) {
      o += ' ';
    } else if (specials.find(c) != std::string_view::npos) {
      o += '\\';
      o += c;
    } else {
      o += c;
    }
  }
  return o;
}
}  // namespace

std::string md_table_cell(const std::string& s) {
  return backslash_escaped(s, "|\\<>[]`&");
}

std::string gp_quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) {
    if (control(c)) {
      o += ' ';
    } else if (c == '\'') {
      o += "''";
    } else {
      o += c;
    }
  }
  return o + "'";
}

std::string md_text(const std::string& s) {
  return backslash_escaped(s, "\\`*_{}[]<>()#!|&~^$@\"'");
}

std::string md_inline(const std::string& s) {
  // Without [ ] no link or image, without < > & no HTML or entity, without ` no code, without
  // $ no TeX math, without \ no escape of our own escapes; * ~ ^ | # ! @ { } would be
  // emphasis, sub/superscript, table cells, headings, images, citations and attributes.
  // '_' stays: inside a word (T_tr) pandoc never reads it as emphasis, and elsewhere it can
  // only italicise.
  return backslash_escaped(s, "\\`*{}[]<>#!|&~^$@");
}

std::string md_code(const std::string& s) {
  std::string t;
  for (char c : s) t += control(c) ? ' ' : c;
  std::size_t longest = 0, run = 0;
  for (char c : t) {
    run = c == '`' ? run + 1 : 0;
    longest = std::max(longest, run);
  }
  const std::string fence(longest + 1, '`');
  const bool pad = !t.empty() && (t.front() == '`' || t.back() == '`');
  return fence + (pad ? " " : "") + t + (pad ? " " : "") + fence;
}

std::string md_unescape(const std::string& s) {
  std::string o;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char n = i + 1 < s.size() ? s[i + 1] : '\0';
    if (s[i] == '\\' && n != '\0' && std::ispunct(static_cast<unsigned char>(n))) {
      o += n;
      ++i;
    } else {
      o += s[i];
    }
  }
  return o;
}

std::string html_text(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      case '\'':
        o += "&#39;";
        break;
      default:
        o += control(c) && c != '\t' ? ' ' : c;
    }
  }
  return o;
}

std::string latex_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (control(c)) {
      o += ' ';
      continue;
    }
    switch (c) {
      case '&':
      case '%':
      case '$':
      case '#':
      case '_':
      case '{':
      case '}':
        o += '\\';
        o += c;
        break;
      case '~':
        o += "\\textasciitilde{}";
        break;
      case '^':
        o += "\\textasciicircum{}";
        break;
      case '\\':
        o += "\\textbackslash{}";
        break;
      case '<':
        o += "\\textless{}";
        break;
      case '>':
        o += "\\textgreater{}";
        break;
      case '|':
        o += "\\textbar{}";
        break;
      default:
        o += c;
    }
  }
  return o;
}

}  // namespace roughgas::reports
