// report.md -> report.html: pandoc with every image embedded; without pandoc a plain converter
// (headings, pipe tables, images as data URIs, lists, paragraphs) so the HTML always exists.
#include <cctype>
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
  std::string o;
  for (char c : md_unescape(md)) {
    if (c == '<') {
      o += "&lt;";
    } else if (c == '>') {
      o += "&gt;";
    } else if (c == '&') {
      o += "&amp;";
    } else if (c == '"') {
      o += "&quot;";
    } else if (c == '\'') {
      o += "&#39;";
    } else {
      o += c;
    }
  }
  return o;
}

std::string builtin_html(const std::string& dir, const std::string& md, const std::string& title) {
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" << esc(title)
    << "</title><style>body{font-family:sans-serif;max-width:70em;margin:auto}table{border-"
       "collapse:collapse}td,th{border:1px solid #ccc;padding:2px 6px}img{max-width:100%}"
       "</style></head><body>\n";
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
      o << "<h" << n << ">" << esc(line.substr(n + 1)) << "</h" << n << ">\n";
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
          o << (header_row ? "<th>" : "<td>") << esc(cellv) << (header_row ? "</th>" : "</td>");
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
      if (src.find("..") != std::string::npos || src.empty() || src[0] == '/') continue;
      std::ifstream f(dir + "/" + src, std::ios::binary);
      std::stringstream bytes;
      bytes << f.rdbuf();
      o << "<figure><img alt=\"" << esc(cap) << "\" src=\"data:image/png;base64,"
        << base64(bytes.str()) << "\"><figcaption>" << esc(cap) << "</figcaption></figure>\n";
    } else if (line.rfind("- ", 0) == 0 || line.rfind("  - ", 0) == 0) {
      if (!in_list) o << "<ul>\n", in_list = true;
      o << "<li>" << esc(line.substr(line.find("- ") + 2)) << "</li>\n";
    } else {
      o << "<p>" << esc(line) << "</p>\n";
    }
  }
  if (in_table) o << "</table>\n";
  if (in_list) o << "</ul>\n";
  o << "</body></html>\n";
  return o.str();
}

}  // namespace

std::string write_html(const std::string& dir, const std::string& title) {
  std::error_code ec;
  const std::string html = dir + "/report.html";
  if (!pandoc_version().empty()) {
    // pandoc writes a unique temporary beside report.html, renamed into place when it succeeds.
    const std::string tmp = make_temp_file(html);
    const std::string base = "cd " + shell_quote(dir) +
                             " && pandoc report.md -f markdown -t html5 --standalone "
                             "--metadata pagetitle=" +
                             shell_quote(title) + " -o " +
                             shell_quote(fs::path(tmp).filename().string()) + " ";
    // --embed-resources is pandoc >= 2.19; 2.17 (Debian 12) calls it --self-contained.
    const std::string log = make_temp_file(dir + "/pandoc.log");
    if (run_shell(base + "--embed-resources 2>/dev/null") == 0 ||
        run_shell(base + "--self-contained 2>" + shell_quote(fs::path(log).filename().string())) ==
            0) {
      commit_temp_file(tmp, html);
      discard_temp_file(log);
      fs::remove(fs::path(dir) / "pandoc.log", ec);
      return "pandoc (" + pandoc_version() + "), images embedded";
    }
    discard_temp_file(tmp);
    commit_temp_file(log, dir + "/pandoc.log");
  }
  std::ifstream in(dir + "/report.md");
  std::stringstream md;
  md << in.rdbuf();
  write_text_atomic(dir + "/report.html", builtin_html(dir, md.str(), title));
  return pandoc_version().empty() ? "built-in converter (pandoc not found)"
                                  : "built-in converter (pandoc failed, see pandoc.log)";
}

}  // namespace roughgas::reports
