// PCG32 (O'Neill 2014, "PCG: A Family of Simple Fast Space-Efficient Statistically Good Algorithms
// for Random Number Generation"): one small generator per pixel, seeded by the pixel's index as the
// stream, so an image never depends on how rows are shared out among threads.
#pragma once

#include <cstdint>

namespace luz {

class Pcg32 {
public:
    Pcg32(uint64_t seed, uint64_t stream) : inc_((stream << 1u) | 1u) {
        next();
        state_ += seed;
        next();
    }
    uint32_t next() {
        const uint64_t old = state_;
        state_ = old * 6364136223846793005ull + inc_;
        const uint32_t xorshifted = uint32_t(((old >> 18u) ^ old) >> 27u);
        const uint32_t rot = uint32_t(old >> 59u);
        return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
    }
    // Uniform in [0, 1): the top 24 bits, so 1 is never returned in float.
    float uniform() { return float(next() >> 8) * 0x1.0p-24f; }

private:
    uint64_t state_ = 0;
    uint64_t inc_;
};

}  // namespace luz
