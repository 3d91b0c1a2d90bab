// Textures in the ray pass: the textured patches of a TraceScene show irradiance x texel
// reflectance + texel emission at every hit (reflections and refractions included), as the raster
// pass shows them on screen (render/raster/raster_mesh.h), so a mirror shows a checkerboard's checks
// even where one patch covers several of them.
#pragma once

#include <span>

#include <glm/glm.hpp>

#include "radiosity/mesh/patch_mesh.h"
#include "raytrace/trace_scene.h"
#include "scene/scene.h"

namespace luz {

// vertexIrradiance: H per PatchMesh vertex (texturedVertexIrradiance, render/raster/raster_mesh.h), empty
// when the mesh has no textured patch (then nothing changes). Textured triangles get H / pi as
// their corner radiance, their corners' texture coordinates and their material's texture entry.
void addTraceTextures(TraceScene& trace, const Scene& scene, const PatchMesh& mesh,
                      std::span<const glm::dvec3> vertexIrradiance);

}  // namespace luz
