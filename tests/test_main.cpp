#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include "apx/runtime/run_control.hpp"

// As the CLI: GMP's allocation failures throw std::bad_alloc rather than abort().
int main(int argc, char* argv[]) {
  apx::throw_on_gmp_allocation_failure();
  return Catch::Session().run(argc, argv);
}
