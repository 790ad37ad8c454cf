#pragma once
// Bad input from the user (scene file, --set, command line). main() prints what() on stderr
// and exits with code 2, so what() is always exactly one line naming the key, option or file
// and what would have been accepted.
#include <stdexcept>
#include <string>
#include <string_view>

namespace roughgas {

class InputError : public std::runtime_error {
 public:
  explicit InputError(std::string_view message) : std::runtime_error(one_line(message)) {}

  // Control characters (newlines from a quoted TOML key, CLI11's multi-line messages) would
  // break the one-line contract: show them escaped instead.
  static std::string one_line(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (char c : text) {
      const auto u = static_cast<unsigned char>(c);
      if (c == '\n' || c == '\r') {
        if (!out.empty() && out.back() != ' ') out += ' ';
      } else if (c == '\t') {
        out += ' ';
      } else if (u < 0x20 || u == 0x7f) {
        static constexpr char kHex[] = "0123456789abcdef";
        out += "\\x";
        out += kHex[u >> 4];
        out += kHex[u & 0xf];
      } else {
        out += c;
      }
    }
    while (!out.empty() && out.back() == ' ') out.pop_back();
    return out;
  }
};

// The scene API used to live in roughgas::app; the old qualified name keeps working.
namespace app {
using roughgas::InputError;
}  // namespace app

}  // namespace roughgas
