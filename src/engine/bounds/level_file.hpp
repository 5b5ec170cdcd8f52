// The binary file one pass of bounds mode writes after each level (LevelCheckpoint): a header
// (format, byte order, the run's tag, the pass and its shape), the pass's state as length-
// prefixed arrays, and a checksum of it all. Written whole (files.hpp), so a kill leaves the
// previous level's file; read back with every length checked against the bytes left and the
// checksum verified before anything read is used, so a damaged or foreign file is an
// InputError, never a crash. Native byte order and long double: a checkpoint resumes on the
// machine kind that wrote it (the header refuses another). The fields' grammar is apx/bytes.hpp's,
// so that each saved structure lists its fields once, for both (a template on the stream).
// Internal to src/engine/bounds/.
#pragma once
#include <cstdint>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "apx/common/bytes.hpp"
#include "apx/common/files.hpp"

namespace apx::engine {

// Every byte through 64-bit words (the last one zero-padded), chunking-independent.
class StreamHash {
 public:
  void add(const void* data, std::size_t n);
  std::uint64_t value() const;

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ull;
  unsigned char pending_[8] = {};
  std::size_t npending_ = 0;
  std::uint64_t bytes_ = 0;
};

class LevelFileWriter : public FieldWriter<LevelFileWriter> {
 public:
  // `header`: what must match on reading (LevelFileReader::expect).
  LevelFileWriter(const std::string& path, const std::string& header);
  void raw(const void* data, std::size_t n);
  void commit();  // the checksum, then WholeFileWriter::commit

 private:
  void flush();
  WholeFileWriter out_;
  StreamHash hash_;
  std::vector<char> buffer_;
};

class LevelFileReader : public FieldReader<LevelFileReader> {
 public:
  // Opens `path` (exists() is false when there is none) and checks its format and machine kind:
  // an InputError when it is no level file or from another kind of machine.
  explicit LevelFileReader(const std::string& path);
  bool exists() const { return in_ != nullptr; }
  // An InputError unless the file's header is `header` (`what`: "the run's inputs").
  void expect(const std::string& header, const std::string& what);
  // The checksum, and nothing after it: call once the state is read, before it is used.
  void finish();
  [[noreturn]] void damaged(const std::string& why) const;

  // FieldReader's source: every byte counted against the file's length and hashed
  void raw(void* data, std::size_t n);
  std::uint64_t left() const { return left_; }
  [[noreturn]] void short_input() const { damaged("an array runs past the end of the file"); }

 private:
  std::string path_;
  std::unique_ptr<std::ifstream> in_;
  std::uint64_t left_ = 0;
  StreamHash hash_;
};

}  // namespace apx::engine
