#include "format/value_error.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <system_error>

namespace roughgas::format {
namespace {

// A finite decimal: value = d0 x 10^top + d1 x 10^(top-1) + ... (digits as text, so rounding
// acts on the shortest decimal representation, not on the binary value).
struct Decimal {
  bool negative = false;
  std::string digits;  // no leading zeros; "0" for zero
  int top = 0;
};

Decimal shortest(double x) {
  Decimal d;
  d.negative = std::signbit(x);
  if (x == 0.0) {
    d.digits.assign(1, '0');
    return d;
  }
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, std::abs(x), std::chars_format::scientific);
  if (res.ec != std::errc()) throw std::runtime_error("pdg: to_chars failed");
  const std::string s(buf, res.ptr);
  const auto e = s.find('e');
  for (std::size_t i = 0; i < e; ++i) {
    if (s[i] != '.') d.digits += s[i];
  }
  d.top = std::stoi(s.substr(e + 1));
  return d;
}

// Round half away from zero so that the last kept digit sits at decimal place `place`.
Decimal round_to_place(const Decimal& x, int place) {
  Decimal r;
  r.negative = x.negative;
  if (x.digits == "0") {
    r.digits.assign(1, '0');
    r.top = place;
    return r;
  }
  const int keep = x.top - place + 1;
  if (keep <= 0) {
    // Everything lies below the kept place: only the first digit can round up to one unit.
    const bool up = keep == 0 && x.digits[0] >= '5';
    r.digits.assign(1, up ? '1' : '0');
    r.top = place;
    return r;
  }
  std::string kept = x.digits.substr(0, std::min<std::size_t>(x.digits.size(), keep));
  kept.resize(static_cast<std::size_t>(keep), '0');
  r.top = x.top;
  if (static_cast<int>(x.digits.size()) > keep && x.digits[static_cast<std::size_t>(keep)] >= '5') {
    int i = keep - 1;
    while (i >= 0 && kept[static_cast<std::size_t>(i)] == '9')
      kept[static_cast<std::size_t>(i--)] = '0';
    if (i >= 0) {
      ++kept[static_cast<std::size_t>(i)];
    } else {
      kept.insert(kept.begin(), '1');
      ++r.top;
    }
  }
  r.digits = kept;
  return r;
}

// Fixed-point text of a rounded decimal whose last digit is at `place`.
std::string fixed_text(const Decimal& d, int place, bool with_sign) {
  std::string out;
  if (with_sign && d.negative) out += '-';
  const int hi = std::max(d.top, 0);
  const int lo = std::min(place, 0);
  for (int p = hi; p >= lo; --p) {
    char c = '0';
    const int idx = d.top - p;
    if (p <= d.top && p >= place && idx >= 0 && idx < static_cast<int>(d.digits.size())) {
      c = d.digits[static_cast<std::size_t>(idx)];
    }
    // No leading zeros in the integer part (a value rounded to 0 at place 1 is "0").
    if (c == '0' && p > 0 && (out.empty() || out == "-")) continue;
    out += c;
    if (p == 0 && lo < 0) out += '.';
  }
  return out;
}

std::string six_digits(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 6);
  return std::string(buf, res.ptr);
}

}  // namespace

PdgParts pdg_parts(double value, double error, int max_digits) {
  PdgParts out;
  if (!std::isfinite(value)) {
    out.value = "n/a";
    return out;
  }
  if (!std::isfinite(error) || error < 0.0) {
    out.value = six_digits(value);
    out.error = "unavailable";
    return out;
  }
  if (error == 0.0) {
    out.value = six_digits(value);
    out.error.assign(1, '0');
    return out;
  }
  const Decimal e = shortest(error);
  std::string lead = e.digits.substr(0, 3);
  lead.resize(3, '0');
  const int three = std::stoi(lead);
  Decimal er;
  int place;
  if (max_digits <= 1) {
    place = e.top;
    er = round_to_place(e, place);
    if (er.top > e.top) place = er.top;  // 0.96 -> 1: still one digit
  } else if (three <= 354) {
    place = e.top - 1;
    er = round_to_place(e, place);
  } else if (three <= 949) {
    place = e.top;
    er = round_to_place(e, place);
  } else {
    // 950-999: round up to 1000 and keep two digits ("10").
    er.digits.assign(1, '1');
    er.digits.push_back('0');
    er.top = e.top + 1;
    place = e.top;
  }
  const Decimal v = round_to_place(shortest(value), place);
  out.ok = true;
  out.value = fixed_text(v, place, true);
  out.error = fixed_text(er, place, false);
  out.last_place = place;
  return out;
}

std::string pdg_text(double value, double error, int max_digits) {
  const PdgParts p = pdg_parts(value, error, max_digits);
  if (p.value == "n/a") return p.value;
  if (!p.ok) return p.value + (p.error == "0" ? " (error 0)" : " (error unavailable)");
  std::string err = p.error;
  if (p.last_place < 0 && err.rfind("0.", 0) == 0) {
    // Error below one unit: only its significant digits go in the parentheses.
    err = err.substr(2);
    err.erase(0, std::min(err.find_first_not_of('0'), err.size() - 1));
  }
  return p.value + "(" + err + ")";
}

}  // namespace roughgas::format
