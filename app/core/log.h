// Progress and warnings on stderr; --quiet silences progress but never errors.
#pragma once

#include <string>
#include <string_view>

namespace luz::log {

void setQuiet(bool quiet);
bool quiet();

void info(std::string_view message);
void warn(std::string_view message);

// Warns once per distinct key during the process (e.g. "material X clamped").
void warnOnce(std::string_view key, std::string_view message);

// Number of warnings printed so far (tests check that a warning was given).
int warningCount();

}  // namespace luz::log
