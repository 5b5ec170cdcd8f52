// Files in and out (files.hpp).
#include "apx/common/files.hpp"
#include "apx/runtime/ranks.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include "apx/common/error.hpp"

namespace apx {

std::string read_text_file(const std::string& file, const std::string& kind, std::uintmax_t max_bytes) {
  std::error_code ec;
  auto st = std::filesystem::status(file, ec);
  if (ec || !std::filesystem::exists(st)) throw InputError(file, "", "cannot open the file: it does not exist", "check the path");
  if (std::filesystem::is_directory(st))
    throw InputError(file, "", "is a directory, not a " + kind + " file", "give the path of a file");
  if (!std::filesystem::is_regular_file(st))
    throw InputError(file, "", "is not a regular file (a device, pipe or socket)",
                     "save the " + kind + " to a file and pass its path");
  auto size = std::filesystem::file_size(file, ec);
  if (!ec && size > max_bytes)
    throw InputError(file, "", "is " + std::to_string(size) + " bytes, over the limit of " + std::to_string(max_bytes),
                     "is this the right file?");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "", "cannot open the file", "check the path and its permissions");
  std::ostringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  if (text.find('\0') != std::string::npos)
    throw InputError(file, "", "holds NUL bytes: not a text " + kind + " file", "check that this is the right file");
  return text;
}

namespace {
[[noreturn]] void cannot_write(const std::string& path, const std::string& what, int err) {
  std::string fix = "check the folder and its permissions";
  if (err == ENOSPC || err == EDQUOT) fix = "free space on that file system, or write elsewhere";
  if (err == EFBIG) fix = "the file is over the size this process may write (ulimit -f); write elsewhere";
  if (err == EROFS) fix = "write to a writable file system";
  throw InputError(path, "", "cannot write " + what + ": " + std::strerror(err), fix);
}

void refuse_directory(const std::string& path, const std::string& what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError(path, "", "cannot write " + what + ": the path is a directory", "give a file name");
}
}  // namespace

std::string temporary_name(const std::string& path) { return path + ".part-" + std::to_string(::getpid()); }

WholeFileWriter::WholeFileWriter(std::string path, std::string what)
    : path_(std::move(path)), what_(std::move(what)), part_(temporary_name(path_)) {
  if (ranks::rank() != 0) return;  // rank 0 alone writes
  refuse_directory(path_, what_);
  fd_ = ::open(part_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd_ < 0) cannot_write(path_, what_, errno);
}

WholeFileWriter::~WholeFileWriter() {
  if (fd_ < 0) return;
  ::close(fd_);
  std::remove(part_.c_str());
}

void WholeFileWriter::fail(int err) {
  ::close(fd_);
  fd_ = -1;
  std::remove(part_.c_str());
  cannot_write(path_, what_, err);
}

void WholeFileWriter::write(const void* data, std::size_t bytes) {
  if (ranks::rank() != 0) return;
  const char* p = static_cast<const char*>(data);
  for (std::size_t done = 0; done < bytes;) {
    const ssize_t n = ::write(fd_, p + done, bytes - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail(n < 0 ? errno : ENOSPC);
    done += static_cast<std::size_t>(n);
  }
}

void WholeFileWriter::commit() {
  if (ranks::rank() != 0) return;
  if (::fsync(fd_) != 0 && errno != EINVAL) fail(errno);  // EINVAL: a file system without fsync (a pipe-like target)
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {
    const int err = errno;
    std::remove(part_.c_str());
    cannot_write(path_, what_, err);
  }
  publish_file(part_, path_, what_);
}

void write_file_whole(const std::string& path, const std::string& text, const std::string& what) {
  WholeFileWriter out(path, what);
  out.write(text.data(), text.size());
  out.commit();
}

void publish_file(const std::string& temporary, const std::string& path, const std::string& what) {
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const int err = errno;
    std::remove(temporary.c_str());
    if (err == EISDIR) refuse_directory(path, what);
    cannot_write(path, what, err);
  }
}

void check_writable(const std::string& path, const std::string& what) {
  refuse_directory(path, what);
  const std::string part = temporary_name(path);
  const int fd = ::open(part.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) cannot_write(path, what, errno);
  ::close(fd);
  std::remove(part.c_str());
}

}  // namespace apx
