// One ray-casting interface over bvh (Wald 2007 binned SAH), grid (Amanatides & Woo 1987) and none.
// The accelerator is picked by name (--accel) and built once per scene.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "raytrace/accel/brute_force.h"
#include "raytrace/accel/bvh.h"
#include "raytrace/accel/grid.h"
#include "raytrace/accel/ray.h"

namespace luz {

enum class Accel { bvh, grid, none };

const char* accelName(Accel accel);
std::optional<Accel> parseAccel(const std::string& name);  // "bvh", "grid", "none"

// Holds the soup and the one structure built for it. Not copyable cheaply; build once per scene.
class RayCaster {
public:
    // objectOfTriangle: object ids for `none`'s per-object boxes (empty: one object).
    RayCaster(TriangleSoup soup, Accel accel, std::span<const uint32_t> objectOfTriangle = {});

    RayHit closestHit(const Ray& ray, RayCounters& counters) const;
    bool anyHit(const Ray& ray, RayCounters& counters) const;

    Accel accel() const { return accel_; }
    const TriangleSoup& soup() const { return soup_; }
    const Bvh& bvh() const { return bvh_; }
    const UniformGrid& grid() const { return grid_; }
    const BruteForce& bruteForce() const { return none_; }
    double buildSeconds() const { return buildSeconds_; }

private:
    TriangleSoup soup_;
    Accel accel_;
    Bvh bvh_;
    UniformGrid grid_;
    BruteForce none_;
    double buildSeconds_ = 0.0;
};

}  // namespace luz
