#include "serial/bytes.hpp"

#include <boost/crc.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace roughgas {

namespace {
std::uint32_t crc32(std::span<const std::byte> b) {
  boost::crc_32_type crc;
  crc.process_bytes(b.data(), b.size());
  return crc.checksum();
}
}  // namespace

// resize + memcpy rather than insert: g++ 12 warns falsely (stringop-overflow) on insert.
void ByteWriter::append(const void* p, std::size_t n) {
  if (n == 0) return;
  const std::size_t at = buf_.size();
  buf_.resize(at + n);
  std::memcpy(buf_.data() + at, p, n);
}

std::vector<std::byte> frame(std::string_view magic, std::uint32_t version,
                             std::span<const std::byte> payload) {
  ByteWriter w;
  w.put_string(magic);
  w.put(version);
  w.put_bytes(payload);
  w.put(crc32(payload));
  return std::move(w.bytes());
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

std::vector<std::byte> read_file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  std::vector<char> raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> out(raw.size());
  std::memcpy(out.data(), raw.data(), raw.size());
  return out;
}

void write_file_atomic(const std::string& path, std::span<const std::byte> data) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp + ": " + std::strerror(errno));
    out.write(reinterpret_cast<const char*>(data.data()),
              static_cast<std::streamsize>(data.size()));
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + tmp + ": " + std::strerror(errno));
  }
  std::filesystem::rename(tmp, path);
}

void write_text_atomic(const std::string& path, std::string_view text) {
  write_file_atomic(path, std::as_bytes(std::span(text.data(), text.size())));
}

}  // namespace roughgas
