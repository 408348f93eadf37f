#pragma once
// Library errors and notes name the option's field or the function's parameter
// ("BackgroundSource::FromFrameSpec(spec) '9:3': ..."), never a command-line flag; the
// commands show them with the flag that set the value ("--bg-frames '9:3': ...").
#include <string>

namespace hdtrack::app {

// `message` with every library name of a value a flag sets replaced by that flag
// (the table in flag_names.cpp); other text unchanged.
std::string WithFlagNames(std::string message);

}  // namespace hdtrack::app
