#pragma once
// Little binary writer/reader for checkpoints and saved replica results. The on-disk form is
// a magic tag, a format version, a payload length, the payload and its CRC-32 (Boost.CRC),
// so a truncated or foreign file is detected before anything is trusted.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace roughgas {

class ByteWriter {
 public:
  // A writer that only counts what it is given: sizes a buffer before the real pass.
  static ByteWriter counter() {
    ByteWriter w;
    w.counting_ = true;
    return w;
  }
  std::size_t size() const { return counting_ ? counted_ : buf_.size(); }
  void reserve(std::size_t n) { buf_.reserve(n); }
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    append(&v, sizeof(T));
  }
  template <class T>
  void put_vector(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<std::uint64_t>(v.size());
    append(v.data(), v.size() * sizeof(T));
  }
  void put_string(std::string_view s) {
    put<std::uint64_t>(s.size());
    append(s.data(), s.size());
  }
  void put_bytes(std::span<const std::byte> b) {
    put<std::uint64_t>(b.size());
    append(b.data(), b.size());
  }
  void put_raw(std::span<const std::byte> b) { append(b.data(), b.size()); }  // no length
  std::vector<std::byte>& bytes() { return buf_; }

 private:
  // Out of line: inlined into a run of put()s, g++ 12 warns falsely (array-bounds,
  // stringop-overflow) about the copy.
  void append(const void* p, std::size_t n);
  std::vector<std::byte> buf_;
  bool counting_ = false;
  std::size_t counted_ = 0;
};

class ByteReader {
 public:
  explicit ByteReader(std::span<const std::byte> in) : in_(in) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T v;
    std::memcpy(&v, in_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <class T>
  std::vector<T> get_vector() {
    const auto n = get<std::uint64_t>();
    if (n > (in_.size() - pos_) / sizeof(T)) throw std::runtime_error("truncated data");
    std::vector<T> v(n);
    if (n == 0) return v;  // memcpy must not see an empty vector's null data()
    std::memcpy(v.data(), in_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return v;
  }
  std::string get_string() {
    const auto b = get_bytes();
    return std::string(reinterpret_cast<const char*>(b.data()), b.size());
  }
  std::span<const std::byte> get_bytes() {
    const auto n = get<std::uint64_t>();
    need(n);
    auto s = in_.subspan(pos_, n);
    pos_ += n;
    return s;
  }
  bool done() const { return pos_ == in_.size(); }

 private:
  void need(std::size_t n) const {
    if (n > in_.size() - pos_) throw std::runtime_error("truncated data");
  }
  std::span<const std::byte> in_;
  std::size_t pos_ = 0;
};

// Frame a payload as magic + version + length + payload + CRC-32.
std::vector<std::byte> frame(std::string_view magic, std::uint32_t version,
                             std::span<const std::byte> payload);
std::uint32_t crc32(std::span<const std::byte> b);
// frame(magic, version, payload) for the payload that write(ByteWriter&) puts, made in one
// buffer of the exact size: write runs twice (counting, then writing), and a payload of
// hundreds of MB (snapshots, engine states at large N) is neither regrown nor copied.
template <class Write>
std::vector<std::byte> frame_written(std::string_view magic, std::uint32_t version, Write&& write) {
  ByteWriter count = ByteWriter::counter();
  write(count);
  const std::size_t n = count.size();
  ByteWriter w;
  w.reserve(sizeof(std::uint64_t) + magic.size() + sizeof version + sizeof(std::uint64_t) + n +
            sizeof(std::uint32_t));
  w.put_string(magic);
  w.put(version);
  w.put<std::uint64_t>(n);
  const std::size_t at = w.size();
  write(w);
  if (w.size() - at != n) throw std::logic_error("frame_written: the payload changed size");
  w.put(crc32(std::span<const std::byte>(w.bytes()).subspan(at, n)));
  return std::move(w.bytes());
}
// Check and strip the frame; throws std::runtime_error with a reason when anything is off.
std::span<const std::byte> unframe(std::string_view magic, std::uint32_t version,
                                   std::span<const std::byte> file);

// Untrusted folders (docs/bad-input.md): a file is read only when it is a regular file (a FIFO,
// device or socket would hang or never end; opened with O_NONBLOCK so that the check itself
// cannot block) of at most max_bytes, and exactly its size is read. Throws std::runtime_error
// "cannot read PATH: <reason>".
inline constexpr std::size_t kDefaultReadLimit = std::size_t{1} << 34;  // 16 GiB
std::vector<std::byte> read_file_bytes(const std::string& path,
                                       std::size_t max_bytes = kDefaultReadLimit);
std::string read_text_file(const std::string& path, std::size_t max_bytes = kDefaultReadLimit);
// True when PATH names a regular file (following symbolic links), false for anything else.
bool is_regular_file(const std::string& path);
// Writes a unique temporary beside PATH (DIR/.NAME.tmp-XXXXXX, created with O_CREAT | O_EXCL |
// O_NOFOLLOW, so a planted link is never followed), fsyncs it, renames it over PATH and fsyncs
// the folder: readers never see a half-written file. On any failure the temporary is removed
// and std::runtime_error says "cannot write PATH: <reason>"; PATH is then unchanged.
// Refuses (std::runtime_error) a PATH that is the same file as a protected input.
void write_file_atomic(const std::string& path, std::span<const std::byte> data);
void write_text_atomic(const std::string& path, std::string_view text);

// For files another program writes (gnuplot, pandoc): an empty, new temporary beside PATH,
// made as write_file_atomic makes its own; commit renames it over PATH (removing it when that
// fails or PATH is a protected input), discard removes it.
std::string make_temp_file(const std::string& path);
void commit_temp_file(const std::string& temp, const std::string& path);
void discard_temp_file(const std::string& temp);

// The names (no folder) of the files this process wrote directly in DIR through the two
// functions above (DIR spelled as in their paths), each once, in order: manifest.json's list.
std::vector<std::string> files_written_in(const std::string& dir);

// Inputs of the running command (scene file, shards, ...): no write above replaces them,
// compared by filesystem identity (std::filesystem::equivalent).
void protect_input(const std::string& path);
void clear_protected_inputs();

}  // namespace roughgas
