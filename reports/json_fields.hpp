#pragma once
// JSON from a field table per struct: the writer and the reader walk the same table, so each
// key is spelled once (reports/summary_json.cpp holds the tables of summary.json, sweep.json
// and the `roughgas theory` output). Objects are nlohmann's (sorted keys), so the order of a
// table sets only the order of reading. Reading is strict: these files come from other people's
// folders, so the first missing or malformed value throws std::runtime_error naming the file
// and the dotted key (never a crash, never a silent conversion).
//
// A table: template <> struct Table<S> { static auto fields() { return std::tuple{...}; } };
// of field("key", &S::member) with modifiers (below) and custom(...) rows; an optional
// `static void after_read(const In&, S&)` completes what the keys leave derived.
// ArrayTable<S> lists members written as one JSON array ([lo, hi]).
#include <climits>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace roughgas::reports::json_fields {

using nlohmann::json;

inline std::string type_name(const json& j) {
  return j.is_null() ? "null" : j.type_name();
}

// One value of the file and the dotted key that leads to it.
class In {
 public:
  In(const json& j, std::string what, std::string path = "")
      : j_(&j), what_(std::move(what)), path_(std::move(path)) {}

  // Present, even as null (a non-finite number).
  bool has(const std::string& key) const { return j_->is_object() && j_->contains(key); }
  In at(const std::string& key) const {
    if (!j_->is_object()) fail("expected an object, got " + type_name(*j_));
    const auto it = j_->find(key);
    if (it == j_->end()) throw std::runtime_error(what_ + ": missing key " + join(key));
    return In(*it, what_, join(key));
  }
  In at(std::size_t i) const {
    if (!j_->is_array()) fail("expected an array, got " + type_name(*j_));
    if (i >= j_->size()) fail("expected at least " + std::to_string(i + 1) + " elements");
    return In((*j_)[i], what_, path_ + "[" + std::to_string(i) + "]");
  }
  std::size_t size() const {
    if (!j_->is_array()) fail("expected an array, got " + type_name(*j_));
    return j_->size();
  }
  void require_object() const {
    if (!j_->is_object()) fail("expected an object, got " + type_name(*j_));
  }
  const json& raw() const { return *j_; }

  // A JSON number; null (how non-finite numbers are written) reads as NaN.
  double number() const {
    if (j_->is_null()) return NAN;
    if (!j_->is_number()) fail("expected a number, got " + type_name(*j_));
    return j_->get<double>();
  }
  int integer() const {
    if (!j_->is_number_integer()) fail("expected an integer, got " + type_name(*j_));
    const bool in_range =
        j_->is_number_unsigned()
            ? j_->get<std::uint64_t>() <= std::uint64_t{INT_MAX}
            : j_->get<std::int64_t>() >= INT_MIN && j_->get<std::int64_t>() <= INT_MAX;
    if (!in_range) fail("expected an integer of at most 10 digits, got " + j_->dump());
    return j_->get<int>();
  }
  std::uint64_t unsigned_integer() const {
    const bool ok =
        j_->is_number_unsigned() || (j_->is_number_integer() && j_->get<std::int64_t>() >= 0);
    if (!ok) fail("expected a non-negative integer, got " + type_name(*j_));
    return j_->get<std::uint64_t>();
  }
  bool boolean() const {
    if (!j_->is_boolean()) fail("expected true or false, got " + type_name(*j_));
    return j_->get<bool>();
  }
  std::string string() const {
    if (!j_->is_string()) fail("expected a string, got " + type_name(*j_));
    return j_->get<std::string>();
  }
  [[noreturn]] void fail(const std::string& message) const {
    throw std::runtime_error(what_ + ": key " + (path_.empty() ? "(top level)" : path_) + ": " +
                             message);
  }

 private:
  std::string join(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const json* j_;
  std::string what_, path_;
};

template <class T>
struct Codec;  // static json write(const T&); static T read(const In&)
template <class S>
struct Table;
template <class S>
struct ArrayTable;

// ---- rows of a table ----------------------------------------------------------------------

template <class S, class M>
struct Member {
  const char* key;
  M S::*member;
  bool (*when)(const S&) = nullptr;  // written, and read (required), only where true
  void (*check)(const In& value, const S&) = nullptr;  // after reading: fail() if inconsistent
  bool omit_empty = false;       // written only when not empty (M{}); absent reads as empty
  bool may_be_absent = false;    // always written; absent (older files) keeps the default
  bool flatten = false;          // the member's own keys, in this object
  bool null_when_empty = false;  // an empty optional is written as null; null reads as empty

  Member only_when(bool (*p)(const S&)) const {
    return with([&](Member& m) { m.when = p; });
  }
  Member checked(void (*c)(const In&, const S&)) const {
    return with([&](Member& m) { m.check = c; });
  }
  Member omitted_when_empty() const {
    return with([](Member& m) { m.omit_empty = true; });
  }
  Member optional_on_read() const {
    return with([](Member& m) { m.may_be_absent = true; });
  }
  // An optional struct is present when its first key is.
  Member flattened() const {
    return with([](Member& m) { m.flatten = true; });
  }
  Member null_if_empty() const {
    return with([](Member& m) { m.null_when_empty = true; });
  }

 private:
  template <class F>
  Member with(F f) const {
    Member m = *this;
    f(m);
    return m;
  }
};

template <class S, class M>
Member<S, M> field(const char* key, M S::*member) {
  return {key, member};
}

// A key not stored as one member: written from the struct (std::nullopt: not written), and read
// by `read` from the enclosing object (nullptr: derived, not read).
template <class S>
struct Custom {
  const char* key;
  std::optional<json> (*write)(const S&);
  void (*read)(const In& object, const char* key, S&) = nullptr;
};

template <class S>
Custom<S> custom(const char* key, std::optional<json> (*write)(const S&),
                 void (*read)(const In&, const char*, S&) = nullptr) {
  return {key, write, read};
}

// One element of an ArrayTable (the name is for messages).
template <class S, class M>
struct Element {
  const char* name;
  M S::*member;
};
template <class S, class M>
Element<S, M> element(const char* name, M S::*member) {
  return {name, member};
}

// ---- walking a table ----------------------------------------------------------------------

namespace detail {

template <class T>
struct is_optional : std::false_type {};
template <class T>
struct is_optional<std::optional<T>> : std::true_type {};

template <class T>
bool is_empty(const T& v) {
  if constexpr (requires { v.empty(); })
    return v.empty();
  else if constexpr (requires { v == T{}; })
    return v == T{};
  else
    return false;  // a struct: never empty (omitted_when_empty is for containers and enums)
}

template <class S>
concept has_table = requires {
  Table<S>::fields();
};
template <class S>
concept has_array_table = requires {
  ArrayTable<S>::elements();
};

template <class S>
concept has_after_read = requires(const In& in, S& s) {
  Table<S>::after_read(in, s);
};

}  // namespace detail

template <class S>
void write_fields(const S& s, json& j);
template <class S>
void read_fields(const In& in, S& s);

template <class S>
json write_object(const S& s) {
  json j = json::object();
  write_fields(s, j);
  return j;
}

// `in` must be an object; after_read runs once every row was read.
template <class S>
S read_object(const In& in) {
  in.require_object();
  S s{};
  read_fields(in, s);
  if constexpr (detail::has_after_read<S>) Table<S>::after_read(in, s);
  return s;
}

namespace detail {

template <class S, class M>
void write_row(const Member<S, M>& f, const S& s, json& j) {
  if (f.when && !f.when(s)) return;
  const M& v = s.*(f.member);
  if (f.omit_empty && is_empty(v)) return;
  const auto put = [&](const auto& x) {
    using T = std::decay_t<decltype(x)>;
    if constexpr (has_table<T>)
      if (f.flatten) return write_fields(x, j);
    j[f.key] = Codec<T>::write(x);
  };
  if constexpr (is_optional<M>::value) {
    if (v)
      put(*v);
    else if (f.null_when_empty)
      j[f.key] = nullptr;
  } else {
    put(v);
  }
}

template <class S>
void write_row(const Custom<S>& f, const S& s, json& j) {
  if (auto v = f.write(s)) j[f.key] = std::move(*v);
}

template <class T>
const char* first_key() {
  return std::get<0>(Table<T>::fields()).key;
}

template <class S, class M>
void read_row(const Member<S, M>& f, const In& in, S& s) {
  if (f.when && !f.when(s)) return;
  M& v = s.*(f.member);
  if constexpr (is_optional<M>::value) {
    using T = typename M::value_type;
    if constexpr (has_table<T>)
      if (f.flatten) {
        if (in.has(first_key<T>())) v = read_object<T>(in);
        return;
      }
  } else if constexpr (has_table<M>) {
    if (f.flatten) {
      v = read_object<M>(in);
      return;
    }
  }
  if (!in.has(f.key)) {
    if (is_optional<M>::value || f.omit_empty || f.may_be_absent) return;
    in.at(f.key);  // throws: missing key
  }
  const In x = in.at(f.key);
  if constexpr (is_optional<M>::value) {
    using T = typename M::value_type;
    // null is NaN for a number; for anything else (and null_if_empty), an empty optional.
    if (x.raw().is_null() && (f.null_when_empty || !std::is_same_v<T, double>))
      v.reset();
    else
      v = Codec<T>::read(x);
  } else {
    v = Codec<M>::read(x);
  }
  if (f.check) f.check(x, s);
}

template <class S>
void read_row(const Custom<S>& f, const In& in, S& s) {
  if (f.read) f.read(in, f.key, s);
}

}  // namespace detail

template <class S>
void write_fields(const S& s, json& j) {
  std::apply([&](const auto&... f) { (detail::write_row(f, s, j), ...); }, Table<S>::fields());
}

template <class S>
void read_fields(const In& in, S& s) {
  std::apply([&](const auto&... f) { (detail::read_row(f, in, s), ...); }, Table<S>::fields());
}

// ---- codecs -------------------------------------------------------------------------------

template <>
struct Codec<double> {
  static json write(double v) { return v; }  // non-finite: dumped as null
  static double read(const In& in) { return in.number(); }
};
template <>
struct Codec<int> {
  static json write(int v) { return v; }
  static int read(const In& in) { return in.integer(); }
};
template <>
struct Codec<std::uint64_t> {
  static json write(std::uint64_t v) { return v; }
  static std::uint64_t read(const In& in) { return in.unsigned_integer(); }
};
template <>
struct Codec<bool> {
  static json write(bool v) { return v; }
  static bool read(const In& in) { return in.boolean(); }
};
template <>
struct Codec<std::string> {
  static json write(const std::string& v) { return v; }
  static std::string read(const In& in) { return in.string(); }
};

template <class T>
struct Codec<std::vector<T>> {
  static json write(const std::vector<T>& v) {
    json j = json::array();
    for (const auto& x : v) j.push_back(Codec<T>::write(x));
    return j;
  }
  static std::vector<T> read(const In& in) {
    std::vector<T> v;
    for (std::size_t i = 0; i < in.size(); ++i) v.push_back(Codec<T>::read(in.at(i)));
    return v;
  }
};

template <class T>
struct Codec<std::map<std::string, T>> {
  static json write(const std::map<std::string, T>& m) {
    json j = json::object();
    for (const auto& [k, v] : m) j[k] = Codec<T>::write(v);
    return j;
  }
  static std::map<std::string, T> read(const In& in) {
    in.require_object();
    std::map<std::string, T> m;
    for (const auto& [k, v] : in.raw().items()) m.emplace(k, Codec<T>::read(in.at(k)));
    return m;
  }
};

// Key-value pairs as an object: written in key order, read in key order.
template <class T>
struct Codec<std::vector<std::pair<std::string, T>>> {
  static json write(const std::vector<std::pair<std::string, T>>& v) {
    json j = json::object();
    for (const auto& [k, x] : v) j[k] = Codec<T>::write(x);
    return j;
  }
  static std::vector<std::pair<std::string, T>> read(const In& in) {
    in.require_object();
    std::vector<std::pair<std::string, T>> v;
    for (const auto& [k, x] : in.raw().items()) v.emplace_back(k, Codec<T>::read(in.at(k)));
    return v;
  }
};

template <class A, class B>
struct Codec<std::pair<A, B>> {
  static json write(const std::pair<A, B>& p) {
    return json::array({Codec<A>::write(p.first), Codec<B>::write(p.second)});
  }
  static std::pair<A, B> read(const In& in) {
    if (in.size() != 2) in.fail("expected an array of 2 elements");
    return {Codec<A>::read(in.at(0)), Codec<B>::read(in.at(1))};
  }
};

// A struct with a Table: an object.
template <detail::has_table S>
struct Codec<S> {
  static json write(const S& s) { return write_object(s); }
  static S read(const In& in) { return read_object<S>(in); }
};

// A struct with an ArrayTable: an array, e.g. [lo, hi].
template <detail::has_array_table S>
struct Codec<S> {
  static json write(const S& s) {
    json j = json::array();
    std::apply(
        [&](const auto&... e) {
          (j.push_back(Codec<std::decay_t<decltype(s.*(e.member))>>::write(s.*(e.member))), ...);
        },
        ArrayTable<S>::elements());
    return j;
  }
  static S read(const In& in) {
    const auto elements = ArrayTable<S>::elements();
    if (in.size() != std::tuple_size_v<decltype(elements)>) {
      std::string shape;
      std::apply(
          [&](const auto&... e) {
            ((shape += (shape.empty() ? "" : ", ") + std::string(e.name)), ...);
          },
          elements);
      in.fail("expected [" + shape + "]");
    }
    S s{};
    std::size_t i = 0;
    std::apply(
        [&](const auto&... e) {
          ((s.*(e.member) = Codec<std::decay_t<decltype(s.*(e.member))>>::read(in.at(i++))), ...);
        },
        elements);
    return s;
  }
};

}  // namespace roughgas::reports::json_fields
