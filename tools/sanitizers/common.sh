# Sourced by tools/sanitize.sh and tools/fuzz.sh (from the repository root): the sanitizers'
# run-time options, every report fatal, with the suppressions beside this file, and the
# ASan+UBSan build both use (build-fuzz/: clang 14, with the libFuzzer harnesses).
supp="$PWD/tools/sanitizers"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$supp/tsan.supp"

# Both sanitizer builds: -O1 with line tables (what a sanitizer's report needs) and a unity build
# (CMAKE_UNITY_BUILD: the heavy headers parsed once per batch of files), which together build in
# about a third of the time of -O2 -g file by file; every test's TIMEOUT is tripled.
sanitizer_build_flags=(-DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only -DNDEBUG" -DCMAKE_UNITY_BUILD=ON
  -DAPX_TIMEOUT_FACTOR=3 -DBUILD_TESTING=ON)
configure_address_build() {
  cmake -S . -B build-fuzz "${sanitizer_build_flags[@]}" -DAPX_SANITIZE=address -DAPX_FUZZ=ON >/dev/null
}
configure_thread_build() {
  cmake -S . -B build-tsan "${sanitizer_build_flags[@]}" -DAPX_SANITIZE=thread >/dev/null
}
