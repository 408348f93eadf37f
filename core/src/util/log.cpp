#include "hdtrack/core/util/log.h"

#include <atomic>
#include <cstdio>

namespace hdtrack {
namespace {
std::atomic<int> g_level{static_cast<int>(LogLevel::Normal)};

void Emit(const char* prefix, const std::string& message) {
  std::fprintf(stderr, "%s%s\n", prefix, message.c_str());
  std::fflush(stderr);
}
}  // namespace

void SetLogLevel(LogLevel level) { g_level = static_cast<int>(level); }
LogLevel GetLogLevel() { return static_cast<LogLevel>(g_level.load()); }

void LogInfo(const std::string& message) {
  if (g_level >= static_cast<int>(LogLevel::Normal)) Emit("", message);
}
void LogVerbose(const std::string& message) {
  if (g_level >= static_cast<int>(LogLevel::Verbose)) Emit("", message);
}
void LogWarning(const std::string& message) { Emit("warning: ", message); }

}  // namespace hdtrack
