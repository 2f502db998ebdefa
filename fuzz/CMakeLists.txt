# libFuzzer targets, one per reader (fuzz/readers.h, docs/fuzzing.md), and
# their ctests (label `fuzz`): the seeds written by the project's writers,
# a run of V2M_FUZZ_SECONDS per reader, and the inputs that once found a
# crash (fuzz/regressions/<reader>/), run once each.
set(V2M_FUZZ_SECONDS 20 CACHE STRING "Seconds each fuzz ctest runs its fuzzer")

add_library(v2m_fuzz_readers STATIC readers.cc)
target_include_directories(v2m_fuzz_readers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(v2m_fuzz_readers PUBLIC v2m_io v2m_pipeline)

add_executable(v2m_fuzz_write_seeds write_seeds.cc)
target_link_libraries(v2m_fuzz_write_seeds PRIVATE v2m_fuzz_readers)
set(seeds "${CMAKE_CURRENT_BINARY_DIR}/seeds")
add_test(NAME fuzz_seeds COMMAND v2m_fuzz_write_seeds "${seeds}")
set_tests_properties(fuzz_seeds PROPERTIES LABELS fuzz FIXTURES_SETUP fuzz_seeds)

add_custom_target(v2m_fuzzers)
add_dependencies(v2m_fuzzers v2m_fuzz_write_seeds)
foreach(reader colmap_text colmap_binary ply obj pfm colmap_depth par projmatrix manifest)
  set(target v2m_fuzz_${reader})
  add_executable(${target} fuzz_reader.cc)
  target_compile_definitions(${target} PRIVATE V2M_FUZZ_READER="${reader}")
  target_link_libraries(${target} PRIVATE v2m_fuzz_readers -fsanitize=fuzzer)
  add_dependencies(v2m_fuzzers ${target})
  # The corpus grows in the build folder; -malloc_limit_mb makes a reader
  # that trusts a size field from the file fail instead of swapping.
  set(corpus "${CMAKE_CURRENT_BINARY_DIR}/corpus/${reader}")
  add_test(NAME fuzz_${reader}
           COMMAND sh -c "mkdir -p '${corpus}' && exec '$<TARGET_FILE:${target}>' -max_total_time=${V2M_FUZZ_SECONDS} \
-rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=10 -print_final_stats=1 '${corpus}' '${seeds}/${reader}'")
  set_tests_properties(fuzz_${reader} PROPERTIES LABELS fuzz FIXTURES_REQUIRED fuzz_seeds
                       ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
  file(GLOB regressions "${CMAKE_CURRENT_SOURCE_DIR}/regressions/${reader}/*")
  if(regressions)
    add_test(NAME fuzz_${reader}_regressions COMMAND ${target} ${regressions})
    set_tests_properties(fuzz_${reader}_regressions PROPERTIES LABELS fuzz)
  endif()
endforeach()
