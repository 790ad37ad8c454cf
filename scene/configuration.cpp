#include "scene/configuration.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <string_view>
#include <system_error>
#include <vector>

#include "scene/input_error.hpp"

namespace roughgas {
namespace {

constexpr std::size_t kHeaderBytes = 4096;   // the two header lines
constexpr std::size_t kBytesPerDisk = 1024;  // a line of ~10 numbers, generous

struct Fail {
  std::string path;
  [[noreturn]] void operator()(const std::string& why) const {
    throw InputError("initial.configuration: " + path.substr(0, 200) + ": " + why);
  }
};

std::string read_bounded(const std::string& path, std::size_t max_bytes, const Fail& fail) {
  const auto not_regular = [](mode_t mode) {
    return std::string(S_ISDIR(mode)    ? "it is a directory"
                       : S_ISFIFO(mode) ? "it is a FIFO (named pipe)"
                       : S_ISSOCK(mode) ? "it is a socket"
                       : S_ISCHR(mode)  ? "it is a character device"
                       : S_ISBLK(mode)  ? "it is a block device"
                                        : "it is not a regular file") +
           ", not a regular file";
  };
  // Non-blocking open and a check on the descriptor: a FIFO never blocks (as parse.cpp).
  errno = 0;
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
    fail(errno ? std::error_code(errno, std::generic_category()).message() : "cannot open it");
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) fail("cannot stat it");
  if (!S_ISREG(st.st_mode)) fail(not_regular(st.st_mode));
  if (static_cast<std::uint64_t>(st.st_size) > max_bytes)
    fail("larger than " + std::to_string(max_bytes) + " bytes, the most " +
         "system.N disks take (" + std::to_string(st.st_size) + " bytes)");
  std::string text(static_cast<std::size_t>(st.st_size) + 1, '\0');
  std::size_t got = 0;
  while (got < text.size()) {
    const ssize_t k = ::read(fd, text.data() + got, text.size() - got);
    if (k < 0 && errno == EINTR) continue;
    if (k < 0) fail("read error");
    if (k == 0) break;
    got += static_cast<std::size_t>(k);
  }
  if (got > max_bytes) fail("larger than " + std::to_string(max_bytes) + " bytes");
  text.resize(got);
  return text;
}

std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> w;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t b = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > b) w.push_back(line.substr(b, i - b));
  }
  return w;
}

bool to_double(std::string_view t, double& v) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  return ec == std::errc{} && p == t.data() + t.size();
}

// The value of KEY="..." or KEY=word in the comment line ("" when absent).
std::string_view attribute(std::string_view line, std::string_view key) {
  for (std::size_t at = line.find(key); at != std::string_view::npos; at = line.find(key, at + 1)) {
    if (at > 0 && line[at - 1] != ' ') continue;
    std::size_t i = at + key.size();
    if (i >= line.size() || line[i] != '=') continue;
    ++i;
    if (i < line.size() && line[i] == '"') {
      const std::size_t e = line.find('"', i + 1);
      if (e == std::string_view::npos) return {};
      return line.substr(i + 1, e - i - 1);
    }
    const std::size_t e = line.find(' ', i);
    return line.substr(i, e == std::string_view::npos ? std::string_view::npos : e - i);
  }
  return {};
}

}  // namespace

std::shared_ptr<const engine::Configuration> read_configuration(const std::string& path,
                                                                const engine::Model& m) {
  const Fail fail{path};
  const auto N = static_cast<std::size_t>(m.N);
  const std::string text = read_bounded(path, kHeaderBytes + kBytesPerDisk * N, fail);
  std::string_view rest = text;
  std::size_t line_no = 0;
  const auto next_line = [&]() -> std::string_view {
    if (rest.empty())
      fail("ends after line " + std::to_string(line_no) + ", expected " + std::to_string(N) +
           " disks");
    const std::size_t e = rest.find('\n');
    const std::string_view l = rest.substr(0, e);
    rest = e == std::string_view::npos ? std::string_view{} : rest.substr(e + 1);
    ++line_no;
    return l;
  };
  const auto count = words(next_line());
  double n_file = 0;
  if (count.size() != 1 || !to_double(count[0], n_file) || !(n_file >= 0) ||
      n_file != std::floor(n_file))
    fail("line 1 must be the number of disks");
  if (n_file != static_cast<double>(N))
    fail("holds " + std::string(count[0].substr(0, 20)) +
         " disks, system.N = " + std::to_string(N));
  const std::string_view comment = next_line();

  // The box: Lattice="L 0 0 0 L 0 0 0 Z" must be the square of system.N and area_fraction.
  const auto lattice = words(attribute(comment, "Lattice"));
  double lx = 0, ly = 0;
  if (lattice.size() != 9 || !to_double(lattice[0], lx) || !to_double(lattice[4], ly))
    fail("line 2 has no Lattice=\"L 0 0 0 L 0 0 0 Z\" (the box)");
  const double L = m.box_length();
  if (!(std::abs(lx - L) <= 1e-9 * L) || !(std::abs(ly - L) <= 1e-9 * L))
    fail("box " + std::string(lattice[0].substr(0, 30)) + " x " +
         std::string(lattice[4].substr(0, 30)) + " differs from the box side " + std::to_string(L) +
         " of system.N and system.area_fraction");

  // Columns from Properties=name:type:count:...; pos needed, velo and omega_z optional.
  const std::string_view props = attribute(comment, "Properties");
  if (props.empty()) fail("line 2 has no Properties=... (the columns)");
  std::vector<std::string_view> parts;
  for (std::size_t b = 0;;) {
    const std::size_t e = props.find(':', b);
    parts.push_back(props.substr(b, e == std::string_view::npos ? std::string_view::npos : e - b));
    if (e == std::string_view::npos) break;
    b = e + 1;
  }
  if (parts.size() % 3 != 0 || parts.size() > 300)
    fail("Properties= is not name:type:count triples");
  int pos = -1, velo = -1, omega = -1, columns = 0;
  for (std::size_t k = 0; k < parts.size(); k += 3) {
    double c = 0;
    if (!to_double(parts[k + 2], c) || !(c >= 1 && c <= 9) || c != std::floor(c))
      fail("Properties= has a column count that is not 1 to 9");
    const int n = static_cast<int>(c);
    const bool real = parts[k + 1] == "R";
    if (parts[k] == "pos" && real && n >= 2) pos = columns;
    if (parts[k] == "velo" && real && n >= 2) velo = columns;
    if (parts[k] == "omega_z" && real && n == 1) omega = columns;
    columns += n;
  }
  if (pos < 0) fail("Properties= has no pos:R:2 or pos:R:3 column");

  auto c = std::make_shared<engine::Configuration>();
  c->x.resize(N);
  c->y.resize(N);
  if (velo >= 0) c->vx.resize(N), c->vy.resize(N);
  if (omega >= 0 && m.has_rotation()) c->omega.resize(N);
  const auto number = [&](const std::vector<std::string_view>& w, int col, const char* what) {
    double v = 0;
    if (!to_double(w[static_cast<std::size_t>(col)], v) || !std::isfinite(v))
      fail("line " + std::to_string(line_no) + ": " + what + " " +
           std::string(w[static_cast<std::size_t>(col)].substr(0, 30)) + " is not a finite number");
    return v;
  };
  const auto wrap = [L](double v) {
    if (v >= 0.0 && v < L) return v;  // inside: kept bit for bit
    v -= std::floor(v / L) * L;
    return v >= L || v < 0.0 ? 0.0 : v;
  };
  for (std::size_t i = 0; i < N; ++i) {
    const auto w = words(next_line());
    if (w.size() != static_cast<std::size_t>(columns))
      fail("line " + std::to_string(line_no) + " has " + std::to_string(w.size()) +
           " columns, Properties= names " + std::to_string(columns));
    c->x[i] = wrap(number(w, pos, "x"));
    c->y[i] = wrap(number(w, pos + 1, "y"));
    if (velo >= 0) {
      c->vx[i] = number(w, velo, "v_x");
      c->vy[i] = number(w, velo + 1, "v_y");
    }
    if (!c->omega.empty()) c->omega[i] = number(w, omega, "omega_z");
  }

  // No overlapping pair (minimum image), through cells of side >= 2 when the box holds 3.
  const double min_d2 = (2.0 - kConfigurationGapTolerance) * (2.0 - kConfigurationGapTolerance);
  const auto check = [&](std::size_t i, std::size_t j) {
    double dx = c->x[i] - c->x[j], dy = c->y[i] - c->y[j];
    dx -= L * std::round(dx / L);
    dy -= L * std::round(dy / L);
    if (dx * dx + dy * dy < min_d2)
      fail("disks " + std::to_string(i) + " and " + std::to_string(j) + " (lines " +
           std::to_string(i + 3) + ", " + std::to_string(j + 3) + ") overlap: centre distance " +
           std::to_string(std::sqrt(dx * dx + dy * dy)) + " < 2 radii");
  };
  const auto nc = static_cast<std::size_t>(std::floor(L / 2.0));
  if (nc < 3) {
    for (std::size_t i = 0; i < N; ++i)
      for (std::size_t j = i + 1; j < N; ++j) check(i, j);
  } else {
    const double side = L / static_cast<double>(nc);
    std::vector<std::size_t> head(nc * nc, N), next(N, N);
    const auto cell = [&](double v) {
      return std::min(static_cast<std::size_t>(v / side), nc - 1);
    };
    for (std::size_t i = 0; i < N; ++i) {
      const std::size_t k = cell(c->x[i]) * nc + cell(c->y[i]);
      next[i] = head[k];
      head[k] = i;
    }
    for (std::size_t i = 0; i < N; ++i) {
      const std::size_t cx = cell(c->x[i]), cy = cell(c->y[i]);
      for (std::size_t a = 0; a < 3; ++a)
        for (std::size_t b = 0; b < 3; ++b) {
          const std::size_t k = (cx + nc + a - 1) % nc * nc + (cy + nc + b - 1) % nc;
          for (std::size_t j = head[k]; j != N; j = next[j])
            if (j > i) check(i, j);
        }
    }
  }
  return c;
}

}  // namespace roughgas
