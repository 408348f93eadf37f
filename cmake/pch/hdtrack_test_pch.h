// Precompiled for the GoogleTest suites (tests/): the libraries' set and GoogleTest.
#pragma once
#include "hdtrack_pch.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
