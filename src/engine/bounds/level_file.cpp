// Bounds mode's per-level checkpoint files (level_file.hpp).
#include "level_file.hpp"

#include <filesystem>

#include "apx/common/error.hpp"
#include "apx/common/hash.hpp"

namespace apx::engine {

namespace {
constexpr char kMagic[] = "apx-levels/1\n";
constexpr std::size_t kMagicBytes = sizeof kMagic - 1;
// the machine kind: byte order and the long double the block sums keep
constexpr std::uint32_t kByteOrder = 0x01020304u;
constexpr std::uint32_t kLongDouble = sizeof(long double);
constexpr std::size_t kBuffer = 1u << 20;
}  // namespace

void StreamHash::add(const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  bytes_ += n;
  while (n > 0 && npending_ > 0) {  // complete the pending word
    pending_[npending_++] = *p++;
    --n;
    if (npending_ == 8) {
      std::uint64_t w;
      std::memcpy(&w, pending_, 8);
      h_ = hash::combine(h_, w);
      npending_ = 0;
    }
  }
  for (; n >= 8; n -= 8, p += 8) {
    std::uint64_t w;
    std::memcpy(&w, p, 8);
    h_ = hash::combine(h_, w);
  }
  for (; n > 0; --n) pending_[npending_++] = *p++;
}

std::uint64_t StreamHash::value() const {
  std::uint64_t h = h_;
  if (npending_ > 0) {
    unsigned char last[8] = {};
    std::memcpy(last, pending_, npending_);
    std::uint64_t w;
    std::memcpy(&w, last, 8);
    h = hash::combine(h, w);
  }
  return hash::combine(h, bytes_);
}

LevelFileWriter::LevelFileWriter(const std::string& path, const std::string& header) : out_(path, "the checkpoint") {
  buffer_.reserve(kBuffer);
  raw(kMagic, kMagicBytes);
  field(kByteOrder);
  field(kLongDouble);
  field(header);
}

void LevelFileWriter::raw(const void* data, std::size_t n) {
  hash_.add(data, n);
  const char* p = static_cast<const char*>(data);
  if (buffer_.size() + n > kBuffer) flush();
  if (n >= kBuffer) {
    out_.write(p, n);
    return;
  }
  buffer_.insert(buffer_.end(), p, p + n);
}

void LevelFileWriter::flush() {
  out_.write(buffer_.data(), buffer_.size());
  buffer_.clear();
}

void LevelFileWriter::commit() {
  const std::uint64_t sum = hash_.value();
  flush();
  out_.write(&sum, sizeof sum);
  out_.commit();
}

LevelFileReader::LevelFileReader(const std::string& path) : path_(path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path, "", "is not a regular file, so not a checkpoint of bounds mode", "remove it, or start afresh without --resume");
  const auto size = std::filesystem::file_size(path, ec);
  in_ = std::make_unique<std::ifstream>(path, std::ios::binary);
  if (ec || !*in_) throw InputError(path, "", "cannot open the checkpoint", "check its permissions");
  left_ = size;
  if (left_ < kMagicBytes + 8 + 8) damaged("too short for its header");
  left_ -= 8;  // the checksum
  char magic[kMagicBytes];
  raw(magic, kMagicBytes);
  if (std::memcmp(magic, kMagic, kMagicBytes) != 0)
    throw InputError(path, "", "is not a checkpoint of bounds mode (apx-levels/1)", "give the file a --checkpoint run wrote");
  std::uint32_t order = 0, long_double = 0;
  field(order);
  field(long_double);
  if (order != kByteOrder || long_double != kLongDouble)
    throw InputError(path, "", "was written on another kind of machine (byte order or long double)",
                     "resume on the machine kind that wrote it, or start afresh without --resume");
}

void LevelFileReader::expect(const std::string& header, const std::string& what) {
  std::string saved;
  field(saved);
  if (saved != header)
    throw InputError(path_, "", "was written by a run with other " + what + " (" + saved + "; this run " + header + ")",
                     "resume with the same inputs and options, or start afresh without --resume");
}

void LevelFileReader::raw(void* data, std::size_t n) {
  if (n > left_) damaged("it ends early");
  in_->read(static_cast<char*>(data), static_cast<std::streamsize>(n));
  if (!*in_) damaged("it could not be read to its end");
  left_ -= n;
  hash_.add(data, n);
}

void LevelFileReader::finish() {
  if (left_ != 0) damaged("it holds more than the state it records");
  std::uint64_t sum = 0;
  in_->read(reinterpret_cast<char*>(&sum), sizeof sum);
  if (!*in_ || sum != hash_.value()) damaged("its checksum does not match");
}

void LevelFileReader::damaged(const std::string& why) const {
  throw InputError(path_, "", "is a damaged checkpoint of bounds mode: " + why, "remove it and start afresh without --resume");
}

}  // namespace apx::engine
