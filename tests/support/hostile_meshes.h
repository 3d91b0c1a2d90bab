// Hostile geometry as CAD exports have it, built by hand as PatchMeshes: stacked coincident quads,
// a block sunk into a floor, fins a hair apart, a tiny patch lying on a huge one (six orders of
// magnitude in area), a box nested in another with coincident walls. Each inside a closed room,
// so the furnace problem on it has B <= E / (1 - rho) everywhere.
#pragma once

#include <string>
#include <vector>

#include "radiosity/mesh/patch_mesh.h"
#include "support/patch_builder.h"

namespace luz::test {

struct HostileMesh {
    std::string name;
    PatchMesh mesh;
};

inline std::vector<HostileMesh> hostileMeshes() {
    std::vector<HostileMesh> out;
    const glm::vec3 x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
    {
        // Three quads on one plane facing up and one facing down, all over the same square.
        MeshBuilder b;
        b.box(glm::vec3(0.0f), 4.0f, 3, true);
        const glm::vec3 o(1.5f, 1.0f, 1.5f);
        for (int k = 0; k < 3; ++k) b.grid(o, z, x, k + 1);  // normal +y, cut 1, 2 and 3 ways
        b.grid(o, x, z, 2);                                  // normal -y
        out.push_back({"stacked coincident quads", b.mesh});
    }
    {
        // A block whose lower third is below the floor: its faces cross the floor, the floor's
        // patches under it see the block's back faces.
        MeshBuilder b;
        b.box(glm::vec3(0.0f), 4.0f, 4, true);
        b.box(glm::vec3(1.3f, -0.4f, 1.3f), 1.2f, 3, false);
        out.push_back({"block sunk into the floor", b.mesh});
    }
    {
        // Two vertical fins 1e-5 m apart facing each other, and their outer faces.
        MeshBuilder b;
        b.box(glm::vec3(0.0f), 4.0f, 3, true);
        const float gap = 1e-5f;
        const glm::vec3 o(2.0f, 0.5f, 1.0f);
        b.grid(o, y * 2.0f, z * 2.0f, 4);                     // x = 2, normal +x (towards the other)
        b.grid(o + x * gap, z * 2.0f, y * 2.0f, 3);           // x = 2 + gap, normal -x
        b.grid(o - x * 0.01f, z * 2.0f, y * 2.0f, 2);         // its back, normal -x
        b.grid(o + x * (gap + 0.01f), y * 2.0f, z * 2.0f, 2); // the other's back, normal +x
        out.push_back({"fins a hair apart", b.mesh});
    }
    {
        // A 1 cm x 1 cm patch (1e-4 m^2) lying on a 10 m room's floor, whose faces are single
        // 100 m^2 patches: six orders of magnitude apart, on one plane; and one facing down onto it.
        MeshBuilder b;
        b.box(glm::vec3(-5.0f), 10.0f, 1, true);
        const glm::vec3 o(-0.005f, -5.0f, -0.005f);
        b.grid(o, z * 0.01f, x * 0.01f, 1);                   // on the floor, normal +y
        b.grid(o + y * 1e-4f, x * 0.01f, z * 0.01f, 1);       // 0.1 mm above, normal -y (onto it)
        out.push_back({"tiny patch on a huge one", b.mesh});
    }
    {
        // A closed block inside the room and a second, inward box of the same size at the same
        // place (a part and its cavity exported as two solids): coincident walls facing away.
        MeshBuilder b;
        b.box(glm::vec3(0.0f), 4.0f, 3, true);
        b.box(glm::vec3(1.0f, 1.0f, 1.0f), 1.5f, 2, false);
        b.box(glm::vec3(1.0f, 1.0f, 1.0f), 1.5f, 3, true);
        out.push_back({"nested coincident boxes", b.mesh});
    }
    return out;
}

}  // namespace luz::test
