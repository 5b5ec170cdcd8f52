// libFuzzer: the level-checkpoint reader (src/engine/bounds/level_file.hpp) as --resume meets it: the
// input is written as the lower pass's file and the run resumes from it, so the header, every
// length, the checksum and the structure checks of a restored level (offsets, indices, the
// rule's state) are fuzzed, not only exercised. The first byte chooses the run (even: the
// policy's H with the gradient and Hessian, odd: the optimum) and whether the harness appends
// the checksum (bit 1: so that mutations reach the checks behind it) or leaves the bytes as
// they are (the checksum's own check). An InputError (a damaged or foreign file) or a refusal is
// the expected answer; a crash, a sanitizer report or any other exception is a finding.
// Seeds: APX_FUZZ_LEVEL_SEEDS=DIR fuzz_level writes the genuine files of every level of both
// runs into DIR (tests/fuzz/corpus/level/ holds them) and exits.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <unistd.h>

#include "../../src/engine/bounds/level_file.hpp"
#include "apx/engine/bounds.hpp"
#include "fuzz_common.hpp"

namespace {
using namespace apx;

// The run's checkpoint files live in a folder of this process's own, removed at exit.
struct Scratch {
  std::string dir = (std::filesystem::temp_directory_path() / ("apx-fuzz-level-" + std::to_string(getpid()))).string();
  Scratch() { std::filesystem::create_directories(dir); }
  ~Scratch() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
};
const std::string& scratch() {
  static const Scratch s;
  return s.dir;
}

BoundsOptions options_for(bool optimum, const std::string& file, bool resume) {
  BoundsOptions b;
  b.horizon = 4;  // three levels saved
  b.threads = 1;
  b.max_beliefs = 2e4;
  b.gradient = b.hessian = !optimum;
  b.checkpoint.file = file;
  b.checkpoint.tag = "fuzz";
  b.checkpoint.resume = resume;
  return b;
}

void run(bool optimum, const BoundsOptions& b) {
  const Model& m = fuzz::fixed_model();
  if (optimum) {
    (void)bounds_optimum(m, b);
  } else {
    (void)bounds_policy_entropy(m, apx::test::uniform_probabilities(m), b);
  }
}

void write_seeds(const std::string& dir) {
  std::filesystem::create_directories(dir);
  for (int optimum = 0; optimum <= 1; ++optimum) {
    const std::string file = scratch() + "/seed";
    BoundsOptions b = options_for(optimum, file, false);
    b.checkpoint.on_saved = [&](const std::string& pass, int built, int) {
      if (pass != "lower") return;
      std::ifstream in(file + ".lower", std::ios::binary);
      std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      bytes.resize(bytes.size() - 8);  // the harness appends the checksum (first byte's bit 1)
      std::ofstream out(dir + "/seed-" + (optimum ? "optimum" : "policy") + "-level-" + std::to_string(built),
                        std::ios::binary);
      out.put(static_cast<char>(optimum | 2));
      out << bytes;
    };
    run(optimum, b);
  }
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* dir = std::getenv("APX_FUZZ_LEVEL_SEEDS")) {
    write_seeds(dir);
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const bool optimum = data[0] & 1, append_checksum = data[0] & 2;
  const std::string file = scratch() + "/run";
  {
    std::ofstream out(file + ".lower", std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
    if (append_checksum) {
      apx::engine::StreamHash hash;
      hash.add(data + 1, size - 1);
      const std::uint64_t sum = hash.value();
      out.write(reinterpret_cast<const char*>(&sum), sizeof sum);
    }
  }
  std::remove((file + ".upper").c_str());
  apx::fuzz::expecting_refusals([&] { run(optimum, options_for(optimum, file, true)); });
  return 0;
}
