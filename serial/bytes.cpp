#include "serial/bytes.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <boost/crc.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <vector>

namespace roughgas {

std::uint32_t crc32(std::span<const std::byte> b) {
  boost::crc_32_type crc;
  crc.process_bytes(b.data(), b.size());
  return crc.checksum();
}

// resize + memcpy rather than insert: g++ 12 warns falsely (stringop-overflow) on insert.
void ByteWriter::append(const void* p, std::size_t n) {
  if (counting_) {
    counted_ += n;
    return;
  }
  if (n == 0) return;
  const std::size_t at = buf_.size();
  buf_.resize(at + n);
  std::memcpy(buf_.data() + at, p, n);
}

std::vector<std::byte> frame(std::string_view magic, std::uint32_t version,
                             std::span<const std::byte> payload) {
  return frame_written(magic, version, [&](ByteWriter& w) { w.put_raw(payload); });
}

std::span<const std::byte> unframe(std::string_view magic, std::uint32_t version,
                                   std::span<const std::byte> file) {
  ByteReader r(file);
  std::string got;
  try {
    got = r.get_string();
  } catch (const std::runtime_error&) {
    throw std::runtime_error("not a roughgas file (no header)");
  }
  if (got != magic) throw std::runtime_error("not a roughgas " + std::string(magic) + " file");
  const auto v = r.get<std::uint32_t>();
  if (v != version)
    throw std::runtime_error("format version " + std::to_string(v) + ", expected " +
                             std::to_string(version));
  const auto payload = r.get_bytes();
  const auto crc = r.get<std::uint32_t>();
  if (!r.done()) throw std::runtime_error("trailing bytes after the checksum");
  if (crc != crc32(payload)) throw std::runtime_error("checksum mismatch (corrupt file)");
  return payload;
}

namespace {

template <class Buffer>
Buffer read_regular(const std::string& path, std::size_t max_bytes) {
  const auto fail_read = [&](const std::string& why) -> Buffer {
    throw std::runtime_error("cannot read " + path + ": " + why);
  };
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) return fail_read(std::strerror(errno));
  if (!S_ISREG(st.st_mode)) return fail_read("not a regular file");
  const auto size = static_cast<std::size_t>(st.st_size);
  if (st.st_size < 0 || size > max_bytes)
    return fail_read("larger than " + std::to_string(max_bytes) + " bytes");
  // Back to blocking reads (a regular file never blocks, but O_NONBLOCK is not needed).
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  Buffer out(size, typename Buffer::value_type{});
  std::size_t got = 0;
  while (got < size) {
    const ssize_t n = ::read(fd, reinterpret_cast<char*>(out.data()) + got, size - got);
    if (n < 0) {
      if (errno == EINTR) continue;
      return fail_read(std::strerror(errno));
    }
    if (n == 0) break;  // shrank while read: what is there
    got += static_cast<std::size_t>(n);
  }
  out.resize(got);
  return out;
}

}  // namespace

std::vector<std::byte> read_file_bytes(const std::string& path, std::size_t max_bytes) {
  return read_regular<std::vector<std::byte>>(path, max_bytes);
}

std::string read_text_file(const std::string& path, std::size_t max_bytes) {
  return read_regular<std::string>(path, max_bytes);
}

bool is_regular_file(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

namespace {

std::string parent_of(const std::string& path) {
  const auto slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string leaf_of(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// The mode a plain open(O_CREAT, 0666) would give under the process umask.
mode_t file_mode() {
  static const mode_t m = [] {
    const mode_t u = ::umask(022);
    ::umask(u);
    return static_cast<mode_t>(0666 & ~u);
  }();
  return m;
}

std::mutex g_protected_mutex;
std::vector<std::string>& protected_inputs() {
  static std::vector<std::string> v;
  return v;
}

// Throws when `path` is (the same file as) an input of the run.
void refuse_input(const std::string& path) {
  std::lock_guard lock(g_protected_mutex);
  for (const auto& in : protected_inputs()) {
    std::error_code ec;
    if (std::filesystem::equivalent(path, in, ec) && !ec)
      throw std::runtime_error("refusing to write " + path + ": it is the input " + in);
  }
}

[[noreturn]] void fail(const std::string& what, const std::string& path, int err) {
  throw std::runtime_error("cannot " + what + " " + path + ": " + std::strerror(err));
}

}  // namespace

void protect_input(const std::string& path) {
  std::lock_guard lock(g_protected_mutex);
  std::error_code ec;
  const auto abs = std::filesystem::absolute(path, ec);
  protected_inputs().push_back(ec ? path : abs.string());
}

void clear_protected_inputs() {
  std::lock_guard lock(g_protected_mutex);
  protected_inputs().clear();
}

namespace {
std::mutex g_written_mutex;
std::vector<std::string> g_written;
void note_written(const std::string& path) {
  std::lock_guard lock(g_written_mutex);
  g_written.push_back(path);
}
}  // namespace

std::vector<std::string> files_written_in(const std::string& dir) {
  std::lock_guard lock(g_written_mutex);
  std::vector<std::string> out;
  const std::string prefix = dir + "/";
  for (const auto& p : g_written)
    if (p.size() > prefix.size() && p.compare(0, prefix.size(), prefix) == 0 &&
        p.find('/', prefix.size()) == std::string::npos) {
      std::string name = p.substr(prefix.size());
      if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(std::move(name));
    }
  return out;
}

std::string make_temp_file(const std::string& path) {
  std::string name = parent_of(path) + "/." + leaf_of(path) + ".tmp-XXXXXX";
  const int fd = ::mkostemp(name.data(), O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) fail("create a temporary file for", path, errno);
  if (::fchmod(fd, file_mode()) != 0) {
    const int e = errno;
    ::close(fd);
    ::unlink(name.c_str());
    fail("create a temporary file for", path, e);
  }
  ::close(fd);
  return name;
}

void commit_temp_file(const std::string& temp, const std::string& path) {
  try {
    refuse_input(path);
  } catch (...) {
    ::unlink(temp.c_str());
    throw;
  }
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(temp.c_str());
    fail("write", path, e);
  }
  note_written(path);
}

void discard_temp_file(const std::string& temp) {
  ::unlink(temp.c_str());
}

void write_file_atomic(const std::string& path, std::span<const std::byte> data) {
  refuse_input(path);
  // A unique name made with O_CREAT | O_EXCL | O_NOFOLLOW: a link planted in the folder is
  // never followed, and two writers never share a temporary.
  std::string tmp = parent_of(path) + "/." + leaf_of(path) + ".tmp-XXXXXX";
  const int fd = ::mkostemp(tmp.data(), O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) fail("write", path, errno);
  const auto give_up = [&](int err) {
    ::close(fd);
    ::unlink(tmp.c_str());
    fail("write", path, err);
  };
  if (::fchmod(fd, file_mode()) != 0) give_up(errno);
  const char* p = reinterpret_cast<const char*>(data.data());
  std::size_t left = data.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      give_up(errno);
    }
    if (n == 0) give_up(ENOSPC);
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) give_up(errno);
  if (::close(fd) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    fail("write", path, e);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    fail("write", path, e);
  }
  note_written(path);
  // The rename itself reaches the disk with the folder.
  const int dfd = ::open(parent_of(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

void write_text_atomic(const std::string& path, std::string_view text) {
  write_file_atomic(path, std::as_bytes(std::span(text.data(), text.size())));
}

}  // namespace roughgas
