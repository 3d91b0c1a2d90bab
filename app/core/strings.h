// Small text helpers (GCC 12 has no <format>): printf-style formatting into std::string.
#pragma once

#include <cstdarg>
#include <cstdio>
#include <string>

namespace luz {

[[gnu::format(printf, 1, 2)]] inline std::string strf(const char* format, ...) {
    va_list args;
    va_start(args, format);
    va_list copy;
    va_copy(copy, args);
    const int length = std::vsnprintf(nullptr, 0, format, copy);
    va_end(copy);
    std::string out(length > 0 ? size_t(length) : 0, '\0');
    if (length > 0) std::vsnprintf(out.data(), out.size() + 1, format, args);
    va_end(args);
    return out;
}

}  // namespace luz
