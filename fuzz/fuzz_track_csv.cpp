// track.csv reader (hdtrack track --out).
#include "fuzz_input.h"
#include "hdtrack/core/io/track_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = hdtrack::fuzz::WriteInput(data, size, ".csv");
  hdtrack::fuzz::ExpectReadOrError(path, [&] { hdtrack::ReadTrackCsv(path); });
  return 0;
}
