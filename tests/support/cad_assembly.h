// Hostile CAD-like assemblies made on the fly, deterministic from a seed: hundreds of separate
// closed parts (blocks, tessellated tubes, L brackets, hex bolts, rails, legs) on a base plate,
// as CAD exports give them: one mesh and one material per part (materials repeated part after
// part), parts pressed together (coincident faces), touching, interpenetrating (bolts sunk into
// blocks, rails through tubes), nested (a hidden box inside each block), tiny bolts next to a big
// plate. Lit: inside a closed room with a ceiling light panel. Unlit: open, on a ground plate,
// lit by luz's default sky. For the clustering of parts into patches (radiosity/mesh/clustering.h),
// from tests (cadScene) and from the command line (tests/tools/make_cad_assembly.cpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "scene/scene.h"
#include "support/gltf_writer.h"

namespace luz::test {

enum class CadFinish : uint32_t { steel, redPaint, aluminium, rubber, bluePaint, wall, light };

struct CadPart {
    std::string name;
    std::vector<glm::vec3> positions;  // metres, world space
    std::vector<uint32_t> indices;     // counter-clockwise outward
    CadFinish finish = CadFinish::steel;
};

struct CadAssemblyOptions {
    uint32_t seed = 1;
    uint32_t stationsX = 10, stationsZ = 6;  // five parts per station
    uint32_t tubeSegments = 48;              // the tubes carry most of the triangles (8 per segment)
    bool lit = true;                         // closed room and ceiling light; else open under the sky
};

struct CadAssembly {
    std::vector<CadPart> parts;
    GltfCamera camera;
    size_t triangleCount() const;
};

CadAssembly cadAssembly(const CadAssemblyOptions& options = {});

// glTF meshes (one per part, one material each) for gltfScene(). Finishes are rough dielectrics
// (metallic 0, roughness 1): ideal diffuse, rho = base colour; the light emits L_e = 1.
std::vector<GltfMesh> cadGltfMeshes(const CadAssembly& assembly);

// The same as a Scene, one material per part like the loader makes of the glTF (rho and emitted
// radiance as above; baseColor = rho, metallic 0).
Scene cadScene(const CadAssembly& assembly);

// Every part (room included) reflecting rho and emitting radiance L_e: a furnace when lit.
Scene cadFurnace(const CadAssembly& assembly, float rho, float emittedRadiance);

// The small assembly the hostile tests share: 5 x 3 stations (84 parts), tubes of 16 segments.
CadAssemblyOptions smallCadAssemblyOptions();
inline CadAssembly smallCadAssembly() { return cadAssembly(smallCadAssemblyOptions()); }

}  // namespace luz::test
