// The escaping layer (reports/escape.hpp) against hostile strings: for each target, no input
// can end the literal, start markup, a link, an include or a new command.
#include <gtest/gtest.h>

#include <string>
#include <string_view>
#include <vector>

#include "reports/escape.hpp"

namespace roughgas::reports {
namespace {

const std::vector<std::string>& hostile() {
  static const std::vector<std::string> v = {
      "1.7\nsystem(\"touch PWNED\")\n#",
      "a'\nsystem('id')\n'",
      "x\r\nshell",
      "<script>alert(1)</script>",
      "[x](javascript:alert(1))",
      "![i](../secret.txt)",
      "<img src=\"../secret.txt\">",
      "\\input{/etc/passwd}",
      "`code` $x$ | a | b",
      "back\\slash\\",
      "''''",
      std::string("nul\0byte", 8),
      "\x1b[31mred",
  };
  return v;
}

// The content of a gnuplot single-quoted literal: it is closed by the first ' not doubled.
TEST(Escape, GnuplotLiteralNeverEndsEarlyNorSpansLines) {
  for (const auto& s : hostile()) {
    const std::string q = gp_quote(s);
    ASSERT_GE(q.size(), 2u);
    EXPECT_EQ(q.front(), '\'');
    EXPECT_EQ(q.back(), '\'');
    for (char c : q) EXPECT_FALSE(static_cast<unsigned char>(c) < 0x20) << q;
    const std::string inner = q.substr(1, q.size() - 2);
    for (std::size_t i = 0; i < inner.size(); ++i) {
      if (inner[i] != '\'') continue;
      ASSERT_TRUE(i + 1 < inner.size() && inner[i + 1] == '\'') << "literal ends early: " << q;
      ++i;
    }
  }
  EXPECT_EQ(gp_quote("it's"), "'it''s'");
  EXPECT_EQ(gp_quote("a\nb"), "'a b'");
}

// Every markup character of the input arrives backslash-escaped; no line break survives.
void expect_inert_markdown(const std::string& in, const std::string& out,
                           std::string_view markup = "<>[]`$|!&*_\\") {
  for (std::size_t i = 0; i < out.size(); ++i) {
    const char c = out[i];
    EXPECT_FALSE(c == '\n' || c == '\r' || c == '\0') << out;
    if (markup.find(c) != std::string_view::npos) {
      ASSERT_TRUE(i + 1 < out.size()) << "trailing " << c << " in " << out << " from " << in;
      ASSERT_EQ(c, '\\') << "unescaped " << c << " in " << out;
      ++i;
    }
  }
}

TEST(Escape, MarkdownTextAndInlineLeaveNoMarkup) {
  for (const auto& s : hostile()) {
    expect_inert_markdown(s, md_text(s));
    expect_inert_markdown(s, md_inline(s), "<>[]`$|!&*\\");
    // md_unescape gives the text back (control characters as spaces).
    std::string plain = s;
    for (char& c : plain)
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = ' ';
    EXPECT_EQ(md_unescape(md_text(s)), plain);
  }
  // Numbers and sentences read as themselves.
  EXPECT_EQ(md_inline("1.92(6)(3)"), "1.92(6)(3)");
  EXPECT_EQ(md_inline("3.2 (error unavailable)"), "3.2 (error unavailable)");
  EXPECT_EQ(md_inline("0.1.0+4116e95"), "0.1.0+4116e95");
  EXPECT_EQ(md_inline("<b>"), "\\<b\\>");
}

TEST(Escape, MarkdownCodeSpanCannotBeClosedFromInside) {
  for (const auto& s : {std::string("a`b"), std::string("``x``"), std::string("`")}) {
    const std::string c = md_code(s);
    std::size_t fence = 0;
    while (fence < c.size() && c[fence] == '`') ++fence;
    // No run of backticks inside as long as the fence.
    const std::string inner = c.substr(fence, c.size() - 2 * fence);
    EXPECT_EQ(inner.find(std::string(fence, '`')), std::string::npos) << c;
  }
}

TEST(Escape, HtmlTextHasNoTagsOrQuotes) {
  for (const auto& s : hostile()) {
    const std::string h = html_text(s);
    for (char c : {'<', '>', '"', '\''}) EXPECT_EQ(h.find(c), std::string::npos) << h;
  }
  EXPECT_EQ(html_text("a&b"), "a&amp;b");
}

TEST(Escape, LatexHasNoCommandsMathOrComments) {
  for (const auto& s : hostile()) {
    const std::string t = latex_escape(s);
    for (std::size_t i = 0; i < t.size(); ++i) {
      const char c = t[i];
      EXPECT_FALSE(c == '\n' || c == '\r') << t;
      if (c == '$' || c == '%' || c == '#' || c == '&' || c == '_' || c == '{' || c == '}') {
        // only as \$ \% ... or the braces of \textbackslash{} and friends
        const bool escaped = i > 0 && t[i - 1] == '\\';
        const bool empty_group = (c == '{' && i + 1 < t.size() && t[i + 1] == '}') ||
                                 (c == '}' && i > 0 && t[i - 1] == '{');
        EXPECT_TRUE(escaped || empty_group) << "bare " << c << " in " << t;
      }
      if (c == '\\') {
        // a backslash starts only \textbackslash{}-style words or escapes a special
        const std::string rest = t.substr(i + 1, 4);
        EXPECT_TRUE(rest.rfind("text", 0) == 0 ||
                    std::string_view("$%#&_{}").find(t[i + 1]) != std::string_view::npos)
            << t;
      }
    }
    EXPECT_EQ(t.find("\\input"), std::string::npos) << t;
  }
}

}  // namespace
}  // namespace roughgas::reports
