// Precompiled for the hdtrack binary (app/): the libraries' set and the command line
// and JSON libraries its commands include.
#pragma once
#include "hdtrack_pch.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
