// Length-prefixed binary records of plain values, strings and arrays: the encoding of exact
// checkpoints, including the state of accumulators that describe themselves with visit().
#pragma once

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <fmt/format.h>

namespace chute {

class BinaryWriter {
public:
  template <class T> void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    buf_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void text(const std::string& s) {
    pod<std::uint64_t>(s.size());
    buf_ += s;
  }
  template <class T, class A> void column(const std::vector<T, A>& v) {
    pod<std::uint64_t>(v.size());
    if (!v.empty())
      buf_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  // The visitor form: an accumulator's visit(archive) names its fields once, for both ways.
  template <class T, class A> void operator()(const std::vector<T, A>& v) { column(v); }
  template <class T> void operator()(const T& v) { pod(v); }
  const std::string& bytes() const { return buf_; }

private:
  std::string buf_;
};

// Reads what BinaryWriter wrote; every failure is a one-line std::runtime_error naming `source`.
class BinaryReader {
public:
  BinaryReader(const std::string& bytes, std::string source)
      : b_(bytes), source_(std::move(source)) {}
  template <class T> T pod() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T v;
    std::memcpy(&v, b_.data() + at_, sizeof v);
    at_ += sizeof v;
    return v;
  }
  std::string text() {
    const auto n = pod<std::uint64_t>();
    need(n);
    std::string s = b_.substr(at_, n);
    at_ += n;
    return s;
  }
  template <class T, class A> void column(std::vector<T, A>& v, std::uint64_t expected) {
    const auto n = pod<std::uint64_t>();
    if (n != expected)
      throw std::runtime_error(fmt::format(
          "{}: corrupt checkpoint: a column has {} entries, expected {}", source_, n, expected));
    read(v, n);
  }
  template <class T, class A> void operator()(std::vector<T, A>& v) {
    read(v, pod<std::uint64_t>());
  }
  template <class T> void operator()(T& v) { v = pod<T>(); }
  bool done() const { return at_ == b_.size(); }
  std::size_t remaining() const { return b_.size() - at_; }

private:
  // The length is checked against what is left before anything is reserved for it.
  template <class T, class A> void read(std::vector<T, A>& v, std::uint64_t n) {
    if (n > (b_.size() - at_) / sizeof(T))
      fail(fmt::format("a column of {} entries of {} bytes", n, sizeof(T)));
    v.resize(n);
    if (n > 0) // an empty vector's data() may be null, which memcpy must not get
      std::memcpy(v.data(), b_.data() + at_, n * sizeof(T));
    at_ += n * sizeof(T);
  }
  void need(std::uint64_t n) const {
    if (n > b_.size() - at_)
      fail(fmt::format("a record of {} bytes", n));
  }
  [[noreturn]] void fail(const std::string& record) const {
    throw std::runtime_error(
        fmt::format("{}: corrupt checkpoint: {} runs past the end (expected at most {} bytes)",
                    source_, record, b_.size() - at_));
  }
  const std::string& b_;
  std::string source_;
  std::size_t at_ = 0;
};

} // namespace chute
