# libFuzzer harnesses (clang; APX_FUZZ=ON with APX_SANITIZE=address: tools/fuzz.sh). Each links
# the library, instrumented like every other file of this build (-fsanitize=fuzzer-no-link).
foreach(name model policy trajectory numbers pomdp drn level)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE apxcore)
  target_compile_definitions(fuzz_${name} PRIVATE APX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  # ctest: the corpus (seeds and every crash found, now fixed) and a short fixed-seed run
  add_test(NAME fuzz-${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_corpus.sh $<TARGET_FILE:fuzz_${name}>
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${APX_FUZZ_CI_RUNS})
  apx_test_tier(fuzz-${name} "fast;sanitize" 300)
endforeach()
