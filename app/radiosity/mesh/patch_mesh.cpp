// Patch polygons and the triangle lists drawn and traced from them (see patch_mesh.h).
#include "radiosity/mesh/patch_mesh.h"

namespace luz {

PatchPolygon PatchMesh::polygon(uint32_t i, uint32_t k) const {
    const Patch& p = patches[i];
    if (k == 0) return PatchPolygon{p.corners, p.cornerCount, i};
    return extraPolygons[p.firstExtra + k - 1];
}

std::vector<PatchPolygon> PatchMesh::polygons() const {
    std::vector<PatchPolygon> out;
    out.reserve(patches.size() + extraPolygons.size());
    for (uint32_t i = 0; i < patches.size(); ++i)
        for (uint32_t k = 0; k < patches[i].polygonCount(); ++k) out.push_back(polygon(i, k));
    return out;
}

std::vector<uint32_t> PatchMesh::triangleIndices() const {
    std::vector<uint32_t> out;
    out.reserve((patches.size() + extraPolygons.size()) * 6);
    for (uint32_t i = 0; i < patches.size(); ++i)
        for (uint32_t k = 0; k < patches[i].polygonCount(); ++k) {
            const PatchPolygon p = polygon(i, k);
            out.insert(out.end(), {p.corners[0], p.corners[1], p.corners[2]});
            if (p.cornerCount == 4) out.insert(out.end(), {p.corners[0], p.corners[2], p.corners[3]});
        }
    return out;
}

std::vector<uint32_t> PatchMesh::trianglePatches() const {
    std::vector<uint32_t> out;
    for (uint32_t i = 0; i < patches.size(); ++i)
        for (uint32_t k = 0; k < patches[i].polygonCount(); ++k) {
            out.push_back(i);
            if (polygon(i, k).cornerCount == 4) out.push_back(i);
        }
    return out;
}

}  // namespace luz
