# libFuzzer targets for the readers (configure preset "fuzz": clang, ASan+UBSan).
# The build writes the seed corpora (seeds/<target>/) with the project's writers;
# CTest runs each target for about 10 s over them (new inputs go to corpus/<target>/).
set(HDTRACK_FUZZ_TARGETS bvh camera model track_csv landmarks_csv points)
set(HDTRACK_FUZZ_SECONDS 10 CACHE STRING "Seconds each fuzz_* CTest runs its target")

add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE hdtrack_core)
set(seeds_stamp ${CMAKE_CURRENT_BINARY_DIR}/seeds.stamp)
add_custom_command(OUTPUT ${seeds_stamp}
  COMMAND fuzz_make_seeds ${CMAKE_CURRENT_BINARY_DIR}/seeds
  COMMAND ${CMAKE_COMMAND} -E touch ${seeds_stamp}
  DEPENDS fuzz_make_seeds
  COMMENT "Writing the fuzz seed corpora")
add_custom_target(fuzz_seeds ALL DEPENDS ${seeds_stamp})

foreach(target IN LISTS HDTRACK_FUZZ_TARGETS)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${target} PRIVATE hdtrack_core)
  set(corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus/${target})
  add_test(NAME fuzz_${target}
    COMMAND ${CMAKE_COMMAND} -E env sh -c
      "mkdir -p '${corpus}' && exec '$<TARGET_FILE:fuzz_${target}>' -max_total_time=${HDTRACK_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 '${corpus}' '${CMAKE_CURRENT_BINARY_DIR}/seeds/${target}'")
  set_tests_properties(fuzz_${target} PROPERTIES TIMEOUT 120)
endforeach()
target_link_libraries(fuzz_points PRIVATE hdtrack_calibration)
target_link_libraries(fuzz_model PRIVATE nlohmann_json::nlohmann_json)
