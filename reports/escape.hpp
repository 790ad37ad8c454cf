#pragma once
// One escaping layer per target. A result folder may come from someone else
// (docs/bad-input.md): every string read from it (summary.json, sweep.json, manifest.json)
// or given by the user reaches a gnuplot script, report.md, report.html or results.tex only
// through one of these, so that no text can become a command, markup, a link or an include.
#include <string>

namespace roughgas::reports {

// A gnuplot single-quoted literal. gnuplot ends a command at a newline even inside an
// unterminated string (the rest of the line would run as the next command, e.g. system()),
// so every control character becomes a space; a quote is doubled (gnuplot's only escape in
// single quotes: backslashes and $ are literal there).
std::string gp_quote(const std::string& s);

// Text from the user (scene names, paths, --set and --vary values) for report.md: every
// character Markdown or HTML would read as markup is backslash-escaped (so pandoc and the
// built-in converter show it literally: no raw HTML, links or images), control characters
// become spaces.
std::string md_text(const std::string& s);
// Inline text that should read as itself in report.md too (numbers such as "1.92(6)(3)",
// verdict sentences, version strings): the same guarantee as md_text, but the punctuation
// that cannot start markup on its own ( ( ) . , : ; ' " = + - % / ) and '_' (T_tr) stay.
std::string md_inline(const std::string& s);
// A cell of a Markdown pipe table: md_inline's guarantee, and '|' escaped so it cannot end the
// cell.
std::string md_table_cell(const std::string& s);
// The same inside a code span: `s` with a fence longer than any run of backticks in it.
std::string md_code(const std::string& s);
// Undoes md_text's backslash escapes (the built-in HTML converter, which escapes for HTML).
std::string md_unescape(const std::string& s);
// Text for HTML element content and quoted attribute values: & < > " ' as entities, control
// characters (other than tab) as spaces.
std::string html_text(const std::string& s);
// Text for LaTeX: specials escaped, control characters (which would end a % comment) as spaces.
std::string latex_escape(const std::string& s);

}  // namespace roughgas::reports
