// Bytes in and out, one grammar for every file and message apx writes in binary: bounds mode's
// level checkpoints (src/engine/bounds/level_file.hpp), the messages between MPI ranks and the
// packed exact sums they carry. A structure lists its fields once, as field(x) calls on a
// template stream, and the same list writes and reads it (Stream::reading tells which):
//   a trivially copyable value   its bytes, native order
//   a vector of them             its length (64 bits), then its elements
//   a string                     its length (64 bits), then its characters
// FieldWriter and FieldReader give that grammar to any byte sink or source (the CRTP's raw());
// ByteWriter and ByteReader are the in-memory ones. A reader never reads past its end and never
// makes a vector longer than the bytes left could fill: a short or damaged input is the
// source's error (short_input()), never a crash. Light: no other apx header.
#pragma once
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace apx {

template <class Sink>
class FieldWriter {
 public:
  static constexpr bool reading = false;
  template <class T>
  void field(const T& x) {
    static_assert(std::is_trivially_copyable_v<T>);
    sink().raw(&x, sizeof x);
  }
  template <class T>
  void field(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    field(static_cast<std::uint64_t>(v.size()));
    if (!v.empty()) sink().raw(v.data(), v.size() * sizeof(T));
  }
  void field(const std::string& s) {
    field(static_cast<std::uint64_t>(s.size()));
    if (!s.empty()) sink().raw(s.data(), s.size());
  }

 private:
  Sink& sink() { return static_cast<Sink&>(*this); }
};

// Source supplies raw(void*, n) (n bytes, or short_input()), left() (bytes not yet read) and
// short_input() ([[noreturn]]).
template <class Source>
class FieldReader {
 public:
  static constexpr bool reading = true;
  template <class T>
  void field(T& x) {
    static_assert(std::is_trivially_copyable_v<T>);
    source().raw(&x, sizeof x);
  }
  template <class T>
  void field(std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const std::uint64_t n = length(sizeof(T));
    v.resize(n);
    if (n != 0) source().raw(v.data(), n * sizeof(T));
  }
  void field(std::string& s) {
    const std::uint64_t n = length(1);
    s.resize(n);
    if (n != 0) source().raw(s.data(), n);
  }
  template <class T>
  T take() {
    T x;
    field(x);
    return x;
  }

 private:
  Source& source() { return static_cast<Source&>(*this); }
  // a count of elements of `element` bytes, no more than the bytes left hold
  std::uint64_t length(std::size_t element) {
    std::uint64_t n = 0;
    field(n);
    if (n > source().left() / element) source().short_input();
    return n;
  }
};

// Into memory (a message, a packed sum).
class ByteWriter : public FieldWriter<ByteWriter> {
 public:
  void raw(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    bytes_.insert(bytes_.end(), p, p + n);
  }
  std::vector<unsigned char>& bytes() { return bytes_; }
  std::size_t size() const { return bytes_.size(); }

 private:
  std::vector<unsigned char> bytes_;
};

// Out of memory that another part of the same run wrote (a message between ranks): running
// short is an internal error (std::logic_error naming `what`).
class ByteReader : public FieldReader<ByteReader> {
 public:
  ByteReader(const std::vector<unsigned char>& b, const char* what) : p_(b.data()), end_(b.data() + b.size()), what_(what) {}
  ByteReader(const unsigned char* begin, const unsigned char* end, const char* what) : p_(begin), end_(end), what_(what) {}
  void raw(void* data, std::size_t n) {
    if (n > left()) short_input();
    std::memcpy(data, p_, n);
    p_ += n;
  }
  std::size_t left() const { return static_cast<std::size_t>(end_ - p_); }
  // the next n bytes as a reader of their own (a length-prefixed part), skipped here
  ByteReader part(std::size_t n) {
    if (n > left()) short_input();
    const unsigned char* begin = p_;
    p_ += n;
    return ByteReader(begin, p_, what_);
  }
  bool done() const { return p_ == end_; }
  [[noreturn]] void short_input() const { throw std::logic_error(std::string(what_) + ": a message shorter than its fields"); }

 private:
  const unsigned char* p_;
  const unsigned char* end_;
  const char* what_;
};

}  // namespace apx
