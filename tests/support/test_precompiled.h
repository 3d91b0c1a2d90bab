// The headers the test sources parse, precompiled once for every test binary (tests/CMakeLists.txt,
// luz_test_pch; LUZ_PCH=OFF builds without): luz_core's own list plus GoogleTest and the JSON
// reader a third of the tests use to read stats. Nothing of luz's own, so editing a luz header
// never rebuilds it.
#pragma once

#include "precompiled.h"

#include <map>
#include <random>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
