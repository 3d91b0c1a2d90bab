// Per-patch vec4 / dvec4 packing for the GPU solvers, and the Jacobi sweeps' residual read-back.
#include "radiosity/solve/gpu_real.h"

#include <bit>
#include <cstdint>
#include <cstring>

namespace luz {

std::vector<char> packReal(const std::vector<glm::dvec3>& v, bool f64) {
    std::vector<char> out(v.size() * 4 * (f64 ? sizeof(double) : sizeof(float)));
    for (size_t i = 0; i < v.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            if (f64) reinterpret_cast<double*>(out.data())[4 * i + c] = v[i][c];
            else reinterpret_cast<float*>(out.data())[4 * i + c] = float(v[i][c]);
        }
    return out;
}

std::vector<glm::dvec3> unpackReal(const std::vector<char>& bytes, size_t n, bool f64) {
    std::vector<glm::dvec3> out(n);
    for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c)
            out[i][c] = f64 ? reinterpret_cast<const double*>(bytes.data())[4 * i + c]
                            : double(reinterpret_cast<const float*>(bytes.data())[4 * i + c]);
    return out;
}

double sweepResidual(const void* mapped) {
    uint32_t bits[2];
    std::memcpy(bits, mapped, sizeof(bits));
    const double change = std::bit_cast<float>(bits[0]), maxB = std::bit_cast<float>(bits[1]);
    return maxB > 0.0 ? change / maxB : change;
}

}  // namespace luz
