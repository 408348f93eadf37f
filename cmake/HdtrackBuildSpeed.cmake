# The cold build's speed (issue 15; docs/BENCHMARKS.md, "The cold build"): unity builds
# and precompiled headers, per target, both on by default and both private to the build
# (nothing of them is installed or exported).
#
#  - Unity: a target's sources are compiled HDTRACK_UNITY_BATCH at a time in one unit, so
#    the headers they share (Eigen, OpenCV, GoogleTest) are parsed and their templates
#    instantiated and optimised once per batch, not once per file. The price is paid by
#    incremental builds: an edited .cpp recompiles its whole batch (ccache caches batches,
#    not files). HDTRACK_UNITY=OFF compiles file by file, for a developer editing a few
#    files over and over.
#  - Precompiled headers (HDTRACK_PCH): cmake/pch/ (the standard library, Eigen, OpenCV;
#    CLI11 and nlohmann/json for the binary; GoogleTest for the suites), built once for the
#    libraries (by hdtrack_core), once for the binary and once for the suites (by
#    test_core); every other target reuses one of them (REUSE_FROM: same flags).
option(HDTRACK_UNITY "Unity builds: each target's sources compiled HDTRACK_UNITY_BATCH at a time" ON)
set(HDTRACK_UNITY_BATCH 8 CACHE STRING "Sources per unity unit (HDTRACK_UNITY)")
option(HDTRACK_PCH "Precompiled headers (cmake/pch/) for the libraries, the binary and the suites" ON)

set(HDTRACK_PCH_DIR ${CMAKE_CURRENT_LIST_DIR}/pch)

# hdtrack_build_speed(<target> [PCH <header in cmake/pch/> | PCH_FROM <target>] [NO_UNITY])
function(hdtrack_build_speed target)
  cmake_parse_arguments(arg "NO_UNITY" "PCH;PCH_FROM" "" ${ARGN})
  if(HDTRACK_UNITY AND NOT arg_NO_UNITY)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${HDTRACK_UNITY_BATCH})
  endif()
  if(HDTRACK_PCH)
    if(arg_PCH_FROM)
      target_precompile_headers(${target} REUSE_FROM ${arg_PCH_FROM})
    elseif(arg_PCH)
      target_precompile_headers(${target} PRIVATE ${HDTRACK_PCH_DIR}/${arg_PCH})
    endif()
  endif()
endfunction()

# ccache and precompiled headers (ccache's manual, "Precompiled headers"): ccache cannot
# see the macros and __TIME__ uses inside a .gch, and it refuses headers newer than the
# compile's start, which a .gch built in the same build always is; -fpch-preprocess lets
# its preprocessor pass name the .gch instead of expanding the headers it replaces.
if(HDTRACK_PCH AND CMAKE_CXX_COMPILER_LAUNCHER MATCHES "ccache" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env
    CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
    ${CMAKE_CXX_COMPILER_LAUNCHER})
  add_compile_options(-fpch-preprocess)
endif()
