// Dispatch between the BVH (Wald 2007 binned SAH), the grid (Amanatides & Woo 1987) and brute force.
#include "raytrace/accel/accel.h"

#include <chrono>

namespace luz {

const char* accelName(Accel accel) {
    switch (accel) {
        case Accel::bvh: return "bvh";
        case Accel::grid: return "grid";
        case Accel::none: return "none";
    }
    return "?";
}

std::optional<Accel> parseAccel(const std::string& name) {
    if (name == "bvh") return Accel::bvh;
    if (name == "grid") return Accel::grid;
    if (name == "none") return Accel::none;
    return std::nullopt;
}

RayCaster::RayCaster(TriangleSoup soup, Accel accel, std::span<const uint32_t> objectOfTriangle)
    : soup_(std::move(soup)), accel_(accel) {
    const auto start = std::chrono::steady_clock::now();
    switch (accel_) {
        case Accel::bvh: bvh_ = Bvh::build(soup_); break;
        case Accel::grid: grid_ = UniformGrid::build(soup_); break;
        case Accel::none: none_ = BruteForce::build(soup_, objectOfTriangle); break;
    }
    buildSeconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

RayHit RayCaster::closestHit(const Ray& ray, RayCounters& counters) const {
    const PreparedRay p = prepareRay(ray);
    switch (accel_) {
        case Accel::bvh: return bvh_.closestHit(p, soup_, counters);
        case Accel::grid: return grid_.closestHit(p, soup_, counters);
        case Accel::none: break;
    }
    return none_.closestHit(p, soup_, counters);
}

bool RayCaster::anyHit(const Ray& ray, RayCounters& counters) const {
    const PreparedRay p = prepareRay(ray);
    switch (accel_) {
        case Accel::bvh: return bvh_.anyHit(p, soup_, counters);
        case Accel::grid: return grid_.anyHit(p, soup_, counters);
        case Accel::none: break;
    }
    return none_.anyHit(p, soup_, counters);
}

}  // namespace luz
