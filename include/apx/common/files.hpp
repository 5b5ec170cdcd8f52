// Files in and out. Every file apx writes goes through write_file_whole, so that an interrupted
// run (Ctrl-C, a kill, a full disk) leaves the old file or the complete new one, never a prefix.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

namespace apx {

// Largest text file read (model and policy files are small; this stops /dev/zero and the like).
constexpr std::uintmax_t kMaxJsonBytes = 256u << 20;

// The whole of a text file (`kind` names it in messages: "JSON", ".pomdp", "CSV"). Refused with
// an InputError when it does not exist, is a directory or not a regular file (a device would
// never end), is over max_bytes, or holds NUL bytes.
std::string read_text_file(const std::string& file, const std::string& kind, std::uintmax_t max_bytes = kMaxJsonBytes);

// Writes `text` to `path` whole or not at all: into a temporary file in the same folder
// (PATH.part-PID), flushed to the disk (fsync), then renamed over `path` (atomic on POSIX). A
// failure (no space, a read-only folder, a path that is a directory) is an InputError naming the
// path, `what` ("the model") and the system's reason, and leaves no temporary behind.
// Over MPI ranks (ranks.hpp), rank 0 alone writes: on the others both are no-ops.
void write_file_whole(const std::string& path, const std::string& text, const std::string& what);

// A file written whole like write_file_whole, in pieces (a large binary file need not be held
// in memory first): write() appends to the temporary, commit() flushes it to the disk and
// renames it over the path. Failures are write_file_whole's InputErrors; destroyed before
// commit() (an exception, an interrupted run), it removes the temporary and the path keeps its
// old content.
class WholeFileWriter {
 public:
  WholeFileWriter(std::string path, std::string what);
  ~WholeFileWriter();
  WholeFileWriter(const WholeFileWriter&) = delete;
  WholeFileWriter& operator=(const WholeFileWriter&) = delete;
  void write(const void* data, std::size_t bytes);
  void commit();

 private:
  [[noreturn]] void fail(int err);
  std::string path_, what_, part_;
  int fd_ = -1;
};

// The temporary name write_file_whole would use, for files another program writes (gnuplot's
// figures): write there, then publish_file(temporary, path) renames it into place.
std::string temporary_name(const std::string& path);
void publish_file(const std::string& temporary, const std::string& path, const std::string& what);

// Throws the InputError write_file_whole would when `path` cannot be written (checked early,
// before a long run, by creating and removing its temporary).
void check_writable(const std::string& path, const std::string& what);

}  // namespace apx
