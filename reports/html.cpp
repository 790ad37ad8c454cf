// report.md -> report.html: pandoc with every image embedded; without pandoc a plain converter
// (headings, pipe tables, images as data URIs, lists, paragraphs) so the HTML always exists.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "reports/report_parts.hpp"
#include "serial/bytes.hpp"

namespace roughgas::reports {

namespace fs = std::filesystem;

namespace {

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v =
        (unsigned char)in[i] << 16 | (unsigned char)in[i + 1] << 8 | (unsigned char)in[i + 2];
    out += t[v >> 18 & 63], out += t[v >> 12 & 63], out += t[v >> 6 & 63], out += t[v & 63];
  }
  if (i + 1 == in.size()) {
    const unsigned v = (unsigned char)in[i] << 16;
    out += t[v >> 18 & 63], out += t[v >> 12 & 63], out += "==";
  } else if (i + 2 == in.size()) {
    const unsigned v = (unsigned char)in[i] << 16 | (unsigned char)in[i + 1] << 8;
    out += t[v >> 18 & 63], out += t[v >> 12 & 63], out += t[v >> 6 & 63], out += '=';
  }
  return out;
}

// Markdown text (its backslash escapes undone) as HTML text or attribute value.
std::string esc(const std::string& md) {
  return html_text(md_unescape(md));
}

// A relative path inside the folder (or #anchor): no ':', no leading '/', no "..".
bool local_target(const std::string& t) {
  return !t.empty() && t.find(':') == std::string::npos && t[0] != '/' &&
         t.find("..") == std::string::npos && t.find('\\') == std::string::npos;
}

// Inline Markdown of the reports: backslash escapes, `code`, **bold**, [text](link) and the
// anchors the report writes ([]{#NAME}, NAME of letters, digits, '-' and '_').
std::string inline_html(const std::string& md) {
  std::string o, run;
  const auto flush = [&] { o += html_text(run), run.clear(); };
  bool bold = false;
  for (std::size_t i = 0; i < md.size(); ++i) {
    const char c = md[i];
    if (c == '\\' && i + 1 < md.size() && std::ispunct(static_cast<unsigned char>(md[i + 1]))) {
      run += md[++i];
    } else if (c == '`') {
      std::size_t n = md.find_first_not_of('`', i) - i;
      const auto close = md.find(std::string(n, '`'), i + n);
      if (close == std::string::npos) {
        run += md.substr(i, n), i += n - 1;
        continue;
      }
      flush();
      o += "<code>" + html_text(md.substr(i + n, close - i - n)) + "</code>";
      i = close + n - 1;
    } else if (c == '*' && i + 1 < md.size() && md[i + 1] == '*') {
      flush();
      o += bold ? "</strong>" : "<strong>";
      bold = !bold, ++i;
    } else if (md.compare(i, 4, "[]{#") == 0) {
      // An anchor the report wrote (pandoc's empty bracketed span): NAME of letters, digits,
      // '-' and '_'.
      const auto q = md.find('}', i + 4);
      const std::string id = q == std::string::npos ? "" : md.substr(i + 4, q - i - 4);
      const bool ok = !id.empty() && std::all_of(id.begin(), id.end(), [](char x) {
        return std::isalnum(static_cast<unsigned char>(x)) || x == '-' || x == '_';
      });
      if (ok) {
        flush();
        o += "<span id=\"" + id + "\"></span>";
        i = q;
      } else {
        run += c;
      }
    } else if (c == '[') {
      const auto mid = md.find("](", i);
      const auto end = mid == std::string::npos ? mid : md.find(')', mid);
      if (end == std::string::npos) {
        run += c;
        continue;
      }
      flush();
      const std::string href = md.substr(mid + 2, end - mid - 2);
      // Links only to the folder's own files and anchors: no scheme (javascript:, file:), no
      // absolute path, no way out of the folder.
      if (local_target(href)) {
        o += "<a href=\"" + html_text(href) + "\">" + inline_html(md.substr(i + 1, mid - i - 1)) +
             "</a>";
      } else {
        o += inline_html(md.substr(i + 1, mid - i - 1));
      }
      i = end;
    } else {
      run += c;
    }
  }
  flush();
  if (bold) o += "</strong>";
  return o;
}

// The heading's id as pandoc makes it: lower case, spaces as '-', punctuation but '-', '_', '.'
// dropped.
std::string heading_id(const std::string& text) {
  std::string id;
  for (char c : md_unescape(text)) {
    const auto u = static_cast<unsigned char>(c);
    if (std::isalnum(u) || c == '-' || c == '_' || c == '.' || u >= 0x80) {
      id += static_cast<char>(std::tolower(u));
    } else if (c == ' ') {
      id += '-';
    }
  }
  return id;
}

std::string builtin_html(const std::string& dir, const std::string& md, const std::string& title) {
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><meta name=\"viewport\" "
       "content=\"width=device-width, initial-scale=1\"><title>"
    << esc(title) << "</title>" << report_css() << "</head><body>\n";
  std::istringstream in(md);
  std::string line;
  bool in_table = false, header_row = false, in_list = false;
  while (std::getline(in, line)) {
    if (in_table && (line.empty() || line[0] != '|')) o << "</table>\n", in_table = false;
    if (in_list && line.rfind("- ", 0) != 0 && line.rfind("  - ", 0) != 0)
      o << "</ul>\n", in_list = false;
    if (line.empty()) continue;
    if (line[0] == '#') {
      std::size_t n = line.find_first_not_of('#');
      const std::string text = line.substr(n + 1);
      o << "<h" << n << " id=\"" << html_text(heading_id(text)) << "\">" << inline_html(text)
        << "</h" << n << ">\n";
    } else if (line[0] == '|') {
      if (line.find("---|") != std::string::npos) continue;
      if (!in_table) o << "<table>\n", in_table = true, header_row = true;
      o << "<tr>";
      std::string cellv;
      for (std::size_t i = 1; i < line.size(); ++i) {
        if (line[i] == '\\' && i + 1 < line.size() &&
            std::ispunct(static_cast<unsigned char>(line[i + 1]))) {
          cellv += line[i], cellv += line[i + 1], ++i;  // kept for esc() to undo
        } else if (line[i] == '|') {
          o << (header_row ? "<th>" : "<td>") << inline_html(cellv)
            << (header_row ? "</th>" : "</td>");
          cellv.clear();
        } else {
          cellv += line[i];
        }
      }
      o << "</tr>\n";
      header_row = false;
    } else if (line.rfind("![", 0) == 0) {
      const auto a = line.find("](");
      const auto b = line.find(')', a);
      const std::string cap = line.substr(2, a - 2), src = line.substr(a + 2, b - a - 2);
      // Only the report's own figures (NAME.png beside it or in a part's folder) are embedded.
      if (!local_target(src) || !is_regular_file(dir + "/" + src)) continue;
      std::string bytes;
      try {
        bytes = read_text_file(dir + "/" + src, std::size_t{1} << 28);
      } catch (const std::exception&) {
        continue;  // (an image that cannot be read is left out, as one that is missing)
      }
      o << "<figure><img alt=\"" << esc(cap) << "\" src=\"data:image/png;base64," << base64(bytes)
        << "\"><figcaption>" << esc(cap) << "</figcaption></figure>\n";
    } else if (line.rfind("- ", 0) == 0 || line.rfind("  - ", 0) == 0) {
      if (!in_list) o << "<ul>\n", in_list = true;
      o << "<li>" << inline_html(line.substr(line.find("- ") + 2)) << "</li>\n";
    } else {
      o << "<p>" << inline_html(line) << "</p>\n";
    }
  }
  if (in_table) o << "</table>\n";
  if (in_list) o << "</ul>\n";
  o << "</body></html>\n";
  return o.str();
}

}  // namespace

std::string report_css() {
  // The page uses the width: text and tables at a readable size, figures at their own size up
  // to the page's width; a table wider than the page scrolls inside itself.
  return "<style>\n"
         "html{font-size:16px;background:#fff;color:#1a1a1a}\n"
         "body{max-width:none;margin:0;padding:12px 28px 40px;font-family:'DejaVu Sans',"
         "Helvetica,Arial,sans-serif;font-size:16px;line-height:1.4;hyphens:manual}\n"
         "h1{font-size:1.6em;margin:0.3em 0 0.5em}h2{font-size:1.3em;margin:1.2em 0 0.4em;"
         "border-bottom:1px solid #ddd}h3{font-size:1.1em}\n"
         "p,li{max-width:75em}\n"
         "table{border-collapse:collapse;margin:0.4em 0 0.8em;display:block;max-width:100%;"
         "overflow-x:auto;font-size:15px}\n"
         "th,td{padding:2px 12px 2px 6px;border-bottom:1px solid #e4e4e4;text-align:left;"
         "vertical-align:top}\n"
         "th{border-bottom:1px solid #999;background:#f6f6f6}\n"
         "td{font-variant-numeric:tabular-nums}\n"
         // Numbers never break ("1e-\n4"); the last column (verdict, method) wraps.
         "td:not(:last-child){white-space:nowrap}\n"
         "figure{margin:0.8em 0}\n"
         "img{max-width:100%;height:auto;display:block}\n"
         "figcaption{font-size:14px;color:#444;max-width:75em}\n"
         "code{font-size:0.9em;overflow-wrap:anywhere}\n"
         "a{color:#1f5fa8}\n"
         "</style>\n";
}

std::string write_html(const std::string& dir, const std::string& title) {
  std::error_code ec;
  const std::string html = dir + "/report.html";
  if (!pandoc_version().empty()) {
    // pandoc writes a unique temporary beside report.html, renamed into place when it succeeds.
    const std::string tmp = make_temp_file(html);
    // The report's style, after pandoc's own (which would hold the page to 36em).
    const std::string log = make_temp_file(dir + "/pandoc.log");
    const std::string css = make_temp_file(dir + "/report-style.html");
    write_text_atomic(css, report_css());
    // Links and images only to the folder's own files and anchors (no scheme such as
    // javascript: or file:, no absolute path, no ".."): others keep their text only.
    const std::string filter = make_temp_file(dir + "/report-links.lua");
    write_text_atomic(
        filter,
        "local function here(t)\n"
        "  return t ~= '' and not t:find(':') and t:sub(1, 1) ~= '/' and\n"
        "    not t:find('..', 1, true) and not t:find('\\\\', 1, true)\n"
        "end\n"
        "function Link(el) if here(el.target) then return el end return el.content end\n"
        "function Image(el) if here(el.src) then return el end return el.caption end\n");
    const auto leaf = [](const std::string& p) { return fs::path(p).filename().string(); };
    // --embed-resources is pandoc >= 2.19; 2.17 (Debian 12) calls it --self-contained.
    // (The flag this pandoc knows first: each attempt is a process start.)
    int major = 0, minor = 0;
    const bool embed = std::sscanf(pandoc_version().c_str(), "pandoc %d.%d", &major, &minor) == 2 &&
                       (major > 2 || (major == 2 && minor >= 19));
    const auto attempt = [&](const std::string& flag, bool keep_log) {
      ToolCall c;
      // Without raw HTML, raw attributes or raw TeX: text of a folder from elsewhere that
      // slipped past md_text could not become markup (<img src=../secret> would otherwise be
      // embedded by --self-contained). --columns: pipe tables keep their natural widths.
      c.argv = {"pandoc",
                "report.md",
                "-f",
                "markdown-raw_html-raw_attribute-raw_tex",
                "-t",
                "html5",
                "--standalone",
                "--columns=100000",
                "--metadata",
                "pagetitle=" + title,
                "-o",
                leaf(tmp),
                "--include-in-header=" + leaf(css),
                "--lua-filter=" + leaf(filter),
                flag};
      c.cwd = dir;
      if (keep_log) c.stderr_path = log;
      return run_tool(c).status == 0;
    };
    bool ok = false;
    try {
      ok = attempt(embed ? "--embed-resources" : "--self-contained", false) ||
           attempt(embed ? "--self-contained" : "--embed-resources", true);
    } catch (const ToolInterrupted&) {
      for (const auto* t : {&css, &filter, &tmp, &log}) discard_temp_file(*t);
      throw;
    }
    discard_temp_file(css);
    discard_temp_file(filter);
    if (ok) {
      commit_temp_file(tmp, html);
      discard_temp_file(log);
      fs::remove(fs::path(dir) / "pandoc.log", ec);
      return "pandoc (" + pandoc_version() + "), images embedded";
    }
    discard_temp_file(tmp);
    commit_temp_file(log, dir + "/pandoc.log");
  }
  write_text_atomic(dir + "/report.html",
                    builtin_html(dir, read_text_file(dir + "/report.md"), title));
  return pandoc_version().empty() ? "built-in converter (pandoc not found)"
                                  : "built-in converter (pandoc failed, see pandoc.log)";
}

}  // namespace roughgas::reports
