#include "app/output_dir.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>

#include "reports/report.hpp"
#include "scene/input_error.hpp"
#include "serial/bytes.hpp"

namespace roughgas::app {

namespace fs = std::filesystem;

namespace {

constexpr const char* kLockName = ".roughgas.lock";

// Every file and folder a command of roughgas writes at the top of its output folder.
const std::set<std::string>& known_names() {
  static const std::set<std::string> s = {
      "summary.json",     "scene.toml",    "replicas.bin",   "replicas.csv", "histograms.csv",
      "timeseries.csv",   "snapshot.xyz",  "checkpoint.bin", "report.md",    "report.html",
      "results.tex",      "manifest.json", "sweep.json",     "sweep.csv",    "sweep.tex",
      "cost.json",        "cost.csv",      "cost.tex",       "knobs.tex",    "paper.json",
      "paper_tables.tex", "pandoc.log",    "partial",        "theory.csv",   "theory.json",
      "growth.json",      "growth.bin"};
  return s;
}

bool starts_with(const std::string& s, const std::string& p) {
  return s.rfind(p, 0) == 0;
}

// NAME of a temporary: ".NAME.tmp-XXXXXX" (write_file_atomic) or "NAME.tmp" (older versions).
std::string temporary_of(const std::string& name) {
  if (starts_with(name, ".")) {
    const auto p = name.rfind(".tmp-");
    if (p != std::string::npos && p > 1) return name.substr(1, p - 1);
  }
  if (name.size() > 4 && name.compare(name.size() - 4, 4, ".tmp") == 0)
    return name.substr(0, name.size() - 4);
  return {};
}

std::string file_mode_error(const std::string& dir, int err) {
  return "cannot lock output directory " + dir + ": " + std::strerror(err);
}

std::string read_holder(int fd) {
  char buf[512];
  const ssize_t n = pread(fd, buf, sizeof buf - 1, 0);
  if (n <= 0) return {};
  std::string s(buf, static_cast<std::size_t>(n));
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

// Top-level entry of `input` inside `dir`, or "" when the input lies outside it.
std::string entry_inside(const fs::path& dir, const std::string& input) {
  std::error_code ec;
  const fs::path in = fs::weakly_canonical(input, ec);
  if (ec) return {};
  const fs::path d = fs::weakly_canonical(dir, ec);
  if (ec) return {};
  auto di = d.begin();
  auto ii = in.begin();
  for (; di != d.end(); ++di, ++ii)
    if (ii == in.end() || *di != *ii) return {};
  return ii == in.end() ? std::string() : ii->string();
}

// Removes DIR's stale temporaries (".NAME.tmp-XXXXXX" of a NAME roughgas writes, regular
// files only) and says so in one line on stderr.
void remove_stale_temporaries(const std::string& dir) {
  std::vector<std::string> removed;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    const auto p = name.rfind(".tmp-");
    if (!starts_with(name, ".") || p == std::string::npos || name.size() != p + 11) continue;
    const std::string base = temporary_of(name);
    std::error_code te;
    if (base.empty() || !e.is_regular_file(te) || e.is_symlink(te)) continue;
    if (!roughgas_entry(base, false) && !roughgas_entry(base, true)) continue;
    if (fs::remove(e.path(), te)) removed.push_back(name);
  }
  if (removed.empty()) return;
  std::string list;
  for (std::size_t i = 0; i < removed.size() && i < 3; ++i) list += (i ? ", " : "") + removed[i];
  if (removed.size() > 3) list += ", ...";
  std::fprintf(stderr,
               "roughgas: removed %zu temporary file%s a stopped roughgas left in %s (%s)\n",
               removed.size(), removed.size() == 1 ? "" : "s", dir.c_str(), list.c_str());
}

}  // namespace

bool roughgas_entry(const std::string& name, bool paper, bool is_directory) {
  if (name == kLockName) return false;
  const std::string base = temporary_of(name);
  const std::string& n = base.empty() ? name : base;
  if (known_names().count(n)) return true;
  if (paper && (n == "scenes" || n == "fdr")) return true;
  if (starts_with(n, ".roughgas-write-test")) return true;
  // Folders roughgas makes: a sweep's points, cost's levels and knobs, an MPI run's partial.
  if (is_directory) {
    for (const char* p : {"point-", "level-", "knob-", "collapse-replica-"})
      if (starts_with(n, p)) return true;
    // The paper's parts: fig1-fig3, fig2, fig4, beyond-r0.1, beyond-elastic.
    if (paper && (starts_with(n, "fig") || starts_with(n, "beyond-"))) return true;
    return n.find('=') != std::string::npos || n == "partial";
  }
  // Files: figures and their data, and the optional outputs of [observe] (structure curves,
  // trajectories, the snapshot's table); a folder of the user's named figures/ is none.
  const auto ends_with = [&](const char* e) {
    const std::string x(e);
    return n.size() >= x.size() && n.compare(n.size() - x.size(), x.size(), x) == 0;
  };
  for (const char* p : {"fig", "point-", "level-", "knob-", "collapse-replica-", "beyond_"})
    if (starts_with(n, p)) return true;
  if (starts_with(n, "structure_") && ends_with(".csv")) return true;
  if (starts_with(n, "trajectory-") && ends_with(".xyz")) return true;
  return n == "snapshot_figure.csv" || n == "kick_cycle.csv" || n == "report-style.html";
}

std::vector<std::string> point_directories(const std::vector<std::vector<std::string>>& points) {
  // Last parts of the keys, and which of them more than one key has.
  std::map<std::string, std::set<std::string>> keys_of_leaf;
  const auto key_of = [](const std::string& kv) { return kv.substr(0, kv.find('=')); };
  const auto leaf_of_key = [](const std::string& k) {
    const auto dot = k.rfind('.');
    return dot == std::string::npos ? k : k.substr(dot + 1);
  };
  for (const auto& p : points)
    for (const auto& kv : p) keys_of_leaf[leaf_of_key(key_of(kv))].insert(key_of(kv));
  std::vector<std::string> names;
  std::set<std::string> taken;
  for (std::size_t k = 0; k < points.size(); ++k) {
    std::string name;
    for (const auto& kv : points[k]) {
      const std::string key = key_of(kv);
      const std::string leaf = leaf_of_key(key);
      const std::string value = kv.size() > key.size() ? kv.substr(key.size() + 1) : "";
      name += (name.empty() ? "" : ",") + (keys_of_leaf[leaf].size() > 1 ? key : leaf) + "=";
      for (char c : value) {
        const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') ||
                        (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '+' || c == '-';
        name += ok ? c : '_';
      }
    }
    if (name.empty() || name.size() > 200) name = "point-" + std::to_string(k);
    for (std::string base = name; !taken.insert(name).second;)
      name = base + "-" + std::to_string(k), base = name;
    names.push_back(name);
  }
  return names;
}

std::string safe_stem(const std::string& name) {
  std::string s;
  for (char c : name) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    s += ok ? c : '_';
  }
  s.erase(0, s.find_first_not_of('.'));
  if (s.find_first_not_of("._-") == std::string::npos) return "scene";
  return s;
}

std::string shell_words(const std::vector<std::string>& words) {
  std::string out;
  for (const auto& w : words) {
    if (!out.empty()) out += ' ';
    if (!w.empty() && w.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                          "0123456789_./=:,+-@%") == std::string::npos) {
      out += w;
      continue;
    }
    out += '\'';
    for (char c : w) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    out += '\'';
  }
  return out;
}

OutputFolder::OutputFolder(OutputFolder&& o) noexcept
    : dir_(std::move(o.dir_)), fd_(o.fd_), created_(o.created_) {
  o.fd_ = -1;
}

OutputFolder& OutputFolder::operator=(OutputFolder&& o) noexcept {
  if (this != &o) {
    release();
    dir_ = std::move(o.dir_);
    fd_ = o.fd_;
    created_ = o.created_;
    o.fd_ = -1;
  }
  return *this;
}

OutputFolder::~OutputFolder() {
  release();
}

void OutputFolder::release() {
  if (fd_ < 0) return;
  // Unlinked while still held: a command that opened it meanwhile finds, once it holds the
  // lock, that the name no longer leads to its file, and starts again.
  ::unlink((dir_ + "/" + kLockName).c_str());
  ::close(fd_);
  fd_ = -1;
}

void OutputFolder::abandon() {
  release();
  std::error_code ec;
  if (created_ && fs::is_empty(dir_, ec) && !ec) fs::remove(dir_, ec);
}

OutputFolder claim_output_folder(const std::string& dir, const CommandLine& cl,
                                 ClaimOptions options) {
  options.holder = cl.argv;
  options.paper = cl.command == "paper";
  options.merge = cl.command == "merge";
  return claim_output_folder(dir, options);
}

OutputFolder claim_output_folder(const std::string& dir, const ClaimOptions& opt) {
  const bool paper = opt.paper;
  // A stopped MPI run leaves its shards in DIR/partial for `merge DIR DIR/partial/*`: merge
  // reads them there and neither writes nor removes that folder.
  const auto merge_input = [&](const std::string& entry) {
    return opt.merge && entry == "partial";
  };
  // 1. No input may be a file this command writes or removes (checked before anything is made).
  for (const auto& in : opt.inputs) {
    const std::string entry = entry_inside(dir, in);
    if (entry == kLockName)
      throw InputError("the input " + in + " is named like the lock roughgas keeps in " + dir +
                       " (" + kLockName + "): rename it or choose another output directory");
    if (!entry.empty() && !merge_input(entry) &&
        roughgas_entry(entry, paper, fs::is_directory(fs::path(dir) / entry)))
      throw InputError("output directory " + dir + " holds the input " + in +
                       ", which this command would overwrite: choose another output directory");
  }
  OutputFolder f;
  f.dir_ = dir;
  std::error_code ec;
  f.created_ = !fs::exists(dir, ec);
  fs::create_directories(dir, ec);
  if (ec) throw InputError("cannot create output directory " + dir + ": " + ec.message());
  try {
    // 2. Writable (a unique temporary: nothing planted in the folder is followed).
    try {
      discard_temp_file(make_temp_file(dir + "/.roughgas-write-test"));
    } catch (const std::exception&) {
      throw InputError("output directory " + dir + " is not writable");
    }
    // 3. The lock, held until release().
    const std::string lock = dir + "/" + kLockName;
    for (int attempt = 0;; ++attempt) {
      const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
      if (fd < 0) throw InputError(file_mode_error(dir, errno));
      // A file of that name roughgas did not write (its holder line, or empty when a holder
      // was killed before writing it) is the user's: never truncated, never removed.
      if (const std::string h = read_holder(fd); !h.empty() && !starts_with(h, "pid ")) {
        ::close(fd);
        throw InputError("output directory " + dir + " holds a file " + kLockName +
                         " that roughgas did not write: move it or choose another output "
                         "directory");
      }
      if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        const int e = errno;
        std::string holder = read_holder(fd);
        ::close(fd);
        if (e != EWOULDBLOCK) throw InputError(file_mode_error(dir, e));
        throw InputError("output directory " + dir + " is in use by another roughgas (" +
                         (holder.empty() ? std::string("pid unknown") : holder) +
                         "): wait for it to finish or choose another output directory");
      }
      struct stat a {
      }, b{};
      if (::fstat(fd, &a) == 0 && ::lstat(lock.c_str(), &b) == 0 && a.st_dev == b.st_dev &&
          a.st_ino == b.st_ino) {
        f.fd_ = fd;
        break;
      }
      ::close(fd);  // released and removed meanwhile: take the new one
      if (attempt > 20) throw InputError(file_mode_error(dir, EAGAIN));
    }
    std::vector<std::string> words = opt.holder;
    if (words.empty()) words.push_back("roughgas");
    const std::string holder = "pid " + std::to_string(::getpid()) + ": " + shell_words(words);
    if (::ftruncate(f.fd_, 0) != 0 ||
        ::pwrite(f.fd_, (holder + "\n").data(), holder.size() + 1, 0) < 0) {
      // The lock holds regardless; only the holder's name is missing.
    }
    // 3b. Temporaries of a roughgas that was killed (SIGKILL, a crash): with the lock held no
    // other roughgas writes here, so every ".NAME.tmp-XXXXXX" of a roughgas NAME is stale.
    remove_stale_temporaries(dir);
    // 4. An earlier run in the folder: refused, or removed with --replace (only roughgas's own
    // entries; anything else in the folder stays).
    std::error_code rc;
    const bool own = !opt.resume.empty() && fs::equivalent(dir, opt.resume, rc) && !rc;
    if (opt.check_previous && !own) {
      // Temporaries alone (of a run that was killed) are no run; --replace removes them too.
      std::vector<std::string> found, run_files;
      const bool paper_folder = paper || fs::exists(fs::path(dir) / "paper.json");
      for (const auto& e : fs::directory_iterator(dir)) {
        const std::string name = e.path().filename().string();
        if (merge_input(name) || !roughgas_entry(name, paper_folder, e.is_directory())) continue;
        found.push_back(name);
        const bool own_file =
            std::find(opt.own_files.begin(), opt.own_files.end(), name) != opt.own_files.end();
        if (temporary_of(name).empty() && !starts_with(name, ".roughgas-write-test") && !own_file)
          run_files.push_back(name);
      }
      // The files that say most (summary.json, replicas.bin, ...) first.
      std::sort(run_files.begin(), run_files.end(), [](const auto& a, const auto& b) {
        const bool ka = known_names().count(a) > 0, kb = known_names().count(b) > 0;
        return ka != kb ? ka : a < b;
      });
      if (!run_files.empty() && !opt.replace) {
        std::string list;
        for (std::size_t i = 0; i < run_files.size() && i < 4; ++i)
          list += (i ? ", " : "") + run_files[i];
        if (run_files.size() > 4) list += ", ...";
        throw InputError("output directory " + dir + " holds another run (" + list +
                         "): pass --replace to remove that run's files first, or choose another "
                         "output directory");
      }
      // A folder of the earlier run another roughgas is writing (a point of a sweep) stays.
      for (const auto& name : found) {
        const std::string sub = dir + "/" + name + "/" + kLockName;
        const int lfd = ::open(sub.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
        if (lfd < 0) continue;
        const bool busy = ::flock(lfd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK;
        const std::string holder = busy ? read_holder(lfd) : std::string();
        ::close(lfd);
        if (busy)
          throw InputError("--replace: " + dir + "/" + name + " is in use by another roughgas (" +
                           (holder.empty() ? std::string("pid unknown") : holder) +
                           "): wait for it to finish");
      }
      // A run's manifest lists every file that run wrote: only those go (a file of the user's
      // named like one of roughgas's stays). Without a list (an older manifest, a sweep's, a run
      // stopped before its report) the entries roughgas names are removed, as before.
      if (const auto listed = opt.replace ? reports::manifest_files(dir) : std::nullopt) {
        std::vector<std::string> keep;
        for (const auto& name : found) {
          const bool temp =
              !temporary_of(name).empty() || starts_with(name, ".roughgas-write-test");
          const std::string base = temp ? temporary_of(name) : name;
          if (temp || std::find(listed->begin(), listed->end(), base) != listed->end() ||
              name == "manifest.json" || name == "summary.json")
            keep.push_back(name);
        }
        found = std::move(keep);
      }
      for (const auto& name : found) {
        std::error_code re;
        fs::remove_all(fs::path(dir) / name, re);
        if (re)
          throw InputError("--replace: cannot remove " + dir + "/" + name + ": " + re.message());
      }
    }
  } catch (...) {
    f.abandon();
    throw;
  }
  for (const auto& in : opt.inputs) protect_input(in);
  return f;
}

}  // namespace roughgas::app
