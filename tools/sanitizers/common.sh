# Sourced by tools/sanitize.sh and tools/fuzz.sh (from the repository root): the sanitizers'
# run-time options, every report fatal, with the suppressions beside this file, and the
# ASan+UBSan build both use (build-fuzz/: clang 14, with the libFuzzer harnesses).
supp="$PWD/tools/sanitizers"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$supp/lsan.supp"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$supp/tsan.supp"

configure_address_build() {
  cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAPX_SANITIZE=address \
    -DAPX_FUZZ=ON -DBUILD_TESTING=ON >/dev/null
}
