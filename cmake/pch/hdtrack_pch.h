// Precompiled for hdtrack's libraries and tools (cmake/HdtrackBuildSpeed.cmake): the
// standard, Eigen and OpenCV headers most units include, parsed once per build instead
// of once per unit. Only headers every unit may see unchanged go here: no hdtrack header
// (an edit to one would rebuild everything), nothing configured by a macro a unit sets.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
