# Fuzz targets for every decoder a peer or a user reaches (tests/fuzz/README.md).
# Normal build: each target is linked with replay_main.cc and ctest replays tests/fuzz/corpus/<target>/.
# RMX_FUZZ build (clang): each target is a libFuzzer binary fuzz-<target>; `cmake --build . --target fuzz`
# runs them all in turn for FUZZ_SECONDS each and prints executions and crashes.
set(RMX_FUZZ_KINDS property object-svm replay traversability q-reuse image-classifier)
set(RMX_FUZZ_TARGETS envelope mapping config csv)
foreach(kind ${RMX_FUZZ_KINDS})
  list(APPEND RMX_FUZZ_TARGETS payload-${kind})
endforeach()
set(RMX_FUZZ_SECONDS 600 CACHE STRING "Seconds per target for the fuzz run target")

function(rmx_fuzz_target name src)
  if(RMX_FUZZ)
    set(exe fuzz-${name})
    add_executable(${exe} ${src})
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    set(exe fuzz-replay-${name})
    add_executable(${exe} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cc)
    add_test(NAME fuzz_corpus.${name} COMMAND ${exe} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(fuzz_corpus.${name} PROPERTIES LABELS fuzz TIMEOUT 300)
  endif()
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_link_libraries(${exe} PRIVATE ${ARGN})
  set(RMX_FUZZ_EXES ${RMX_FUZZ_EXES} ${exe} PARENT_SCOPE)
endfunction()

rmx_fuzz_target(envelope envelope_fuzz.cc rmx_learn rmx_core)
rmx_fuzz_target(mapping mapping_fuzz.cc rmx_daemon)
rmx_fuzz_target(config config_fuzz.cc rmx_learn rmx_core)
rmx_fuzz_target(csv csv_fuzz.cc rmx_core)
foreach(kind ${RMX_FUZZ_KINDS})
  rmx_fuzz_target(payload-${kind} payload_fuzz.cc rmx_learn rmx_core)
  if(RMX_FUZZ)
    target_compile_definitions(fuzz-payload-${kind} PRIVATE RMX_FUZZ_KIND="${kind}")
  else()
    target_compile_definitions(fuzz-replay-payload-${kind} PRIVATE RMX_FUZZ_KIND="${kind}")
  endif()
endforeach()

if(RMX_FUZZ)
  add_custom_target(fuzz
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run.sh ${CMAKE_BINARY_DIR}/bin ${RMX_FUZZ_SECONDS} ${RMX_FUZZ_TARGETS}
    DEPENDS ${RMX_FUZZ_EXES} USES_TERMINAL)
else()
  add_executable(fuzz-make-seeds make_seeds.cc)
  target_include_directories(fuzz-make-seeds PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_link_libraries(fuzz-make-seeds PRIVATE rmx_learn rmx_core)
endif()
