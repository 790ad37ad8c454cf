// The one binary format: fields round-trip exactly, and the frame (magic, version, length,
// payload, CRC-32) refuses foreign, newer, truncated, padded and corrupted files.
#include "serial/bytes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

using namespace roughgas;

namespace {

struct Pod {
  double a;
  std::int32_t b;
  std::uint32_t c;
};

std::vector<std::byte> sample_payload() {
  ByteWriter w;
  w.put<std::uint8_t>(7);
  w.put(-3.25);
  w.put(std::numeric_limits<double>::quiet_NaN());
  w.put<std::int64_t>(-1);
  w.put(Pod{1.5, -2, 3u});
  w.put_vector(std::vector<double>{1.0, -0.0, 1e-300});
  w.put_vector(std::vector<std::int32_t>{});
  w.put_string("replica");
  w.put_string("");
  const std::byte raw[3] = {std::byte{1}, std::byte{2}, std::byte{255}};
  w.put_bytes(raw);
  return std::move(w.bytes());
}

std::string message_of(std::span<const std::byte> file, std::string_view magic = "test-file",
                       std::uint32_t version = 2) {
  try {
    unframe(magic, version, file);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Bytes, FieldsRoundTripExactly) {
  const auto payload = sample_payload();
  ByteReader r(payload);
  EXPECT_EQ(r.get<std::uint8_t>(), 7);
  EXPECT_EQ(r.get<double>(), -3.25);
  EXPECT_TRUE(std::isnan(r.get<double>()));
  EXPECT_EQ(r.get<std::int64_t>(), -1);
  const auto p = r.get<Pod>();
  EXPECT_EQ(p.a, 1.5);
  EXPECT_EQ(p.b, -2);
  EXPECT_EQ(p.c, 3u);
  const auto v = r.get_vector<double>();
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v[0], 1.0);
  EXPECT_TRUE(std::signbit(v[1]));
  EXPECT_EQ(v[2], 1e-300);
  EXPECT_TRUE(r.get_vector<std::int32_t>().empty());
  EXPECT_EQ(r.get_string(), "replica");
  EXPECT_EQ(r.get_string(), "");
  const auto b = r.get_bytes();
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b[2], std::byte{255});
  EXPECT_TRUE(r.done());
  EXPECT_THROW(r.get<std::uint8_t>(), std::runtime_error);
}

TEST(Bytes, ReaderRefusesLengthsBeyondTheData) {
  ByteWriter w;
  w.put<std::uint64_t>(1ull << 60);  // a vector "length" far beyond the 8 bytes that follow
  w.put<double>(1.0);
  ByteReader r(w.bytes());
  EXPECT_THROW(r.get_vector<double>(), std::runtime_error);
  ByteReader r2(w.bytes());
  EXPECT_THROW(r2.get_bytes(), std::runtime_error);
  ByteReader r3(std::span<const std::byte>(w.bytes().data(), 5));
  EXPECT_THROW(r3.get<std::uint64_t>(), std::runtime_error);
}

TEST(Bytes, FrameRoundTrip) {
  const auto payload = sample_payload();
  const auto file = frame("test-file", 2, payload);
  const auto back = unframe("test-file", 2, file);
  ASSERT_EQ(back.size(), payload.size());
  EXPECT_EQ(std::memcmp(back.data(), payload.data(), payload.size()), 0);
  const std::vector<std::byte> empty;
  EXPECT_TRUE(unframe("test-file", 2, frame("test-file", 2, empty)).empty());
}

TEST(Bytes, FrameRefusesForeignNewerAndDamagedFiles) {
  const auto payload = sample_payload();
  const auto file = frame("test-file", 2, payload);
  EXPECT_NE(message_of(file, "other-file").find("not a roughgas other-file file"),
            std::string::npos);
  EXPECT_NE(message_of(file, "test-file", 3).find("format version 2, expected 3"),
            std::string::npos);
  EXPECT_NE(message_of(std::span<const std::byte>()).find("no header"), std::string::npos);
  for (std::size_t cut = 0; cut < file.size(); ++cut)
    EXPECT_FALSE(message_of(std::span<const std::byte>(file.data(), cut)).empty()) << cut;
  auto longer = file;
  longer.push_back(std::byte{0});
  EXPECT_NE(message_of(longer).find("trailing bytes"), std::string::npos);
  // Every single-bit flip is caught, most of those in the payload by the CRC.
  std::size_t by_crc = 0;
  for (std::size_t at = 0; at < file.size(); ++at) {
    for (int bit = 0; bit < 8; ++bit) {
      auto bad = file;
      bad[at] ^= std::byte{static_cast<unsigned char>(1u << bit)};
      const std::string m = message_of(bad);
      EXPECT_FALSE(m.empty()) << "byte " << at << " bit " << bit;
      by_crc += m.find("checksum mismatch") != std::string::npos;
    }
  }
  EXPECT_GE(by_crc, 8 * payload.size());
}
