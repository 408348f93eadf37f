#pragma once
// Shared by the libFuzzer targets: the readers under test take a path, so each
// input is written to one per-process file first. A reader may refuse an input
// only with hdtrack::Error; any other exception escapes and libFuzzer reports it
// (as the hdtrack binary would report an "internal error").
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <unistd.h>

#include "hdtrack/core/util/error.h"

namespace hdtrack::fuzz {

// Writes the input to $TMPDIR/hdtrack-fuzz-<pid><extension> and returns the path.
inline const std::string& WriteInput(const std::uint8_t* data, std::size_t size, const char* extension) {
  static const std::string path =
      (std::filesystem::temp_directory_path() / ("hdtrack-fuzz-" + std::to_string(::getpid()) + extension)).string();
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file || std::fwrite(data, 1, size, file) != size || std::fclose(file) != 0) {
    std::perror(path.c_str());
    std::abort();
  }
  return path;
}

// Runs `read`; an hdtrack::Error must name the file it was about.
template <typename Read>
void ExpectReadOrError(const std::string& path, Read read) {
  try {
    read();
  } catch (const Error& e) {
    if (std::string(e.what()).find(path) == std::string::npos) {
      std::fprintf(stderr, "error does not name the file %s: %s\n", path.c_str(), e.what());
      std::abort();
    }
  }
}

}  // namespace hdtrack::fuzz
