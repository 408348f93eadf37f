#pragma once
// Messages for the user on stderr, filtered by the --quiet / --verbose level.
// Results (tables a command is asked for) go to stdout and are not filtered.
#include <string>

namespace hdtrack {

enum class LogLevel { Quiet = 0, Normal = 1, Verbose = 2 };

void SetLogLevel(LogLevel level);
LogLevel GetLogLevel();

void LogInfo(const std::string& message);     // shown unless --quiet
void LogVerbose(const std::string& message);  // shown with --verbose
void LogWarning(const std::string& message);  // always shown, prefixed "warning: "

}  // namespace hdtrack
