#include "scene/parse.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <system_error>

#include "scene/configuration.hpp"
#include "scene/describe.hpp"
#include "scene/input_error.hpp"
#include "scene/keys.hpp"
#include "scene/toml_guard.hpp"
#include "scene/validate.hpp"

namespace roughgas {
namespace {

using scene_detail::Context;
using scene_detail::parse_toml;
using scene_detail::quote_text;
using scene_detail::suggestion;

constexpr std::size_t kMaxFileBytes = 16u << 20;  // a scene is a few hundred bytes

// ---------------------------------------------------------------------------------------
// --set KEY=VALUE

// VALUE as a TOML value; anything that is not one (a bare word) is a string.
toml::table parse_override_value(std::string_view value) {
  try {
    toml::table doc = parse_toml("v = " + std::string(value), "--set");
    if (doc.size() == 1 && doc.get("v")) return doc;
  } catch (const InputError&) {
  }
  toml::table doc;
  doc.insert_or_assign("v", std::string(value));
  return doc;
}

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return std::string(s.substr(b, e - b + 1));
}

void apply_override(toml::table& root, const std::string& text, Context& ctx) {
  const auto eq = text.find('=');
  const std::string key = eq == std::string::npos ? trim(text) : trim(text.substr(0, eq));
  if (eq == std::string::npos || key.empty()) {
    throw InputError("--set " + quote_text(text) +
                     ": expected KEY=VALUE with a dotted scene key, e.g. --set collision.r=0.1");
  }
  const KeySpec* spec = find_scene_key(key);
  if (!spec) {
    throw InputError("--set " + InputError::one_line(text).substr(0, 100) + ": unknown key " +
                     InputError::one_line(key).substr(0, 80) + suggestion(key, false));
  }
  toml::table value_doc = parse_override_value(trim(text.substr(eq + 1)));
  toml::node& value = *value_doc.get("v");

  // Walk (and create) the tables above the key.
  toml::table* tbl = &root;
  std::string_view rest = spec->key;
  std::string walked;
  for (auto dot = rest.find('.'); dot != std::string_view::npos; dot = rest.find('.')) {
    const std::string seg(rest.substr(0, dot));
    walked += (walked.empty() ? "" : ".") + seg;
    toml::node* n = tbl->get(seg);
    if (!n) n = tbl->insert_or_assign(seg, toml::table{}).first->second.as_table();
    if (!n->is_table()) {
      throw InputError("--set " + text + ": cannot set " + key + " because " + walked +
                       " is not a table in the scene");
    }
    tbl = n->as_table();
    rest = rest.substr(dot + 1);
  }
  const std::string leaf(rest);

  if (spec->is_table()) {
    // true: present with defaults; false: absent (not simulated); {..}: replaced.
    if (auto b = value.as_boolean()) {
      if (b->get()) {
        if (!tbl->get(leaf)) tbl->insert_or_assign(leaf, toml::table{});
      } else {
        if (spec->required)
          throw InputError("--set " + text + ": [" + key + "] is required and cannot be removed");
        tbl->erase(leaf);
      }
    } else if (auto t = value.as_table()) {
      tbl->insert_or_assign(leaf, std::move(*t));
    } else {
      throw InputError("--set " + text + ": [" + key +
                       "] is a table: give true (present with defaults), false (absent) or an "
                       "inline table such as {f_dr = 50.0}");
    }
  } else {
    value.visit([&](auto&& v) { tbl->insert_or_assign(leaf, std::move(v)); });
  }
  ctx.override_keys.push_back(key);
  ctx.override_texts.push_back(InputError::one_line(text).substr(0, 100));
}

Scene parse_impl(std::string_view text, const std::vector<std::string>& overrides,
                 const std::string& source, bool is_file) {
  toml::table root = parse_toml(text, source);
  Context ctx{source, is_file, {}, {}};
  for (const auto& o : overrides) apply_override(root, o, ctx);
  Scene s = scene_detail::build_scene(ctx, root);
  if (!s.initial_configuration.empty()) {
    // Relative to the scene file (to the working directory for a scene string); kept
    // absolute so the scene.toml a run writes still names the same file.
    namespace fs = std::filesystem;
    fs::path p(s.initial_configuration);
    if (p.is_relative() && is_file) p = fs::path(source).parent_path() / p;
    std::error_code ec;
    const fs::path abs = fs::absolute(p, ec);
    s.initial_configuration = (ec ? p : abs).lexically_normal().string();
    s.configuration = read_configuration(s.initial_configuration, s.model);
  }
  return s;
}

}  // namespace

Scene parse_scene_string(std::string_view toml, const std::vector<std::string>& overrides,
                         std::string name) {
  Scene s = parse_impl(toml, overrides, name, false);
  s.name = std::move(name);
  return s;
}

Scene parse_scene_file(const std::string& path, const std::vector<std::string>& overrides) {
  const auto fail = [&](const std::string& why) {
    throw InputError("cannot read scene file " + path + ": " + why);
  };
  const auto errno_text = [](int err, const char* fallback) {
    return err ? std::error_code(err, std::generic_category()).message() : std::string(fallback);
  };
  // Only a regular file (or a symlink to one) is read: opening a FIFO would block until a
  // writer comes, deaf to SIGINT/SIGTERM, and a device or socket is no scene either. The file
  // is opened non-blocking and checked again on the descriptor, so a FIFO swapped in after
  // the first check cannot block either.
  const auto not_regular = [](mode_t mode) {
    return std::string(S_ISFIFO(mode)   ? "it is a FIFO (named pipe)"
                       : S_ISSOCK(mode) ? "it is a socket"
                       : S_ISCHR(mode)  ? "it is a character device"
                       : S_ISBLK(mode)  ? "it is a block device"
                                        : "it is not a regular file") +
           ", not a regular file";
  };
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) fail("it is a directory");
    if (!S_ISREG(st.st_mode)) fail(not_regular(st.st_mode));
  }
  errno = 0;
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) fail(errno_text(errno, "cannot open it"));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  if (::fstat(fd, &st) != 0) fail(errno_text(errno, "cannot stat it"));
  if (S_ISDIR(st.st_mode)) fail("it is a directory");
  if (!S_ISREG(st.st_mode)) fail(not_regular(st.st_mode));
  std::string text(kMaxFileBytes + 1, '\0');
  std::size_t got = 0;
  while (got < text.size()) {
    const ssize_t k = ::read(fd, text.data() + got, text.size() - got);
    if (k < 0 && errno == EINTR) continue;
    if (k < 0) fail("read error");
    if (k == 0) break;
    got += static_cast<std::size_t>(k);
  }
  text.resize(got);
  if (text.size() > kMaxFileBytes) fail("larger than 16 MiB, not a scene");
  Scene s = parse_impl(text, overrides, path, true);
  s.name = std::filesystem::path(path).stem().string();
  s.source_path = path;
  return s;
}

std::vector<std::string> split_value_list(std::string_view list) {
  std::vector<std::string> items;
  std::string cur;
  int depth = 0;
  char quote = 0;
  for (char c : list) {
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    } else if (c == ',' && depth == 0) {
      items.push_back(trim(cur));
      cur.clear();
      continue;
    }
    cur += c;
  }
  items.push_back(trim(cur));
  return items;
}

}  // namespace roughgas
