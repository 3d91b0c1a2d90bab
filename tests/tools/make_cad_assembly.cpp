// Writes a CAD-like assembly (tests/support/cad_assembly.h) as a glTF file, for luz render and
// luz reference on the command line:
//
//     build/tests/make_cad_assembly OUT.gltf [--seed N] [--unlit] [--stations X Z] [--segments N]
//
// The buffer is embedded (a data URI): one file, about 1.5 MB at the defaults (312 parts, 30 000
// triangles). Deterministic: the same options write the same bytes.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "support/cad_assembly.h"

int main(int argc, char** argv) {
    luz::test::CadAssemblyOptions o;
    std::string out;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto number = [&]() {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "make_cad_assembly: %s needs a value\n", a.c_str());
                std::exit(2);
            }
            return uint32_t(std::strtoul(argv[++i], nullptr, 10));
        };
        if (a == "--seed") o.seed = number();
        else if (a == "--unlit") o.lit = false;
        else if (a == "--stations") o.stationsX = number(), o.stationsZ = number();
        else if (a == "--segments") o.tubeSegments = number();
        else if (!a.empty() && a[0] != '-' && out.empty()) out = a;
        else {
            std::fprintf(stderr, "usage: make_cad_assembly OUT.gltf [--seed N] [--unlit] [--stations X Z] [--segments N]\n");
            return 2;
        }
    }
    if (out.empty() || o.stationsX == 0 || o.stationsZ == 0 || o.tubeSegments < 3) {
        std::fprintf(stderr, "usage: make_cad_assembly OUT.gltf [--seed N] [--unlit] [--stations X Z] [--segments N]\n");
        return 2;
    }
    const luz::test::CadAssembly assembly = luz::test::cadAssembly(o);
    const std::string text = luz::test::gltfScene(luz::test::cadGltfMeshes(assembly), assembly.camera);
    const std::string temporary = out + ".tmp";
    {
        std::ofstream f(temporary, std::ios::binary);
        f << text;
        if (!f) {
            std::fprintf(stderr, "make_cad_assembly: cannot write %s\n", temporary.c_str());
            return 1;
        }
    }
    if (std::rename(temporary.c_str(), out.c_str()) != 0) {
        std::fprintf(stderr, "make_cad_assembly: cannot rename %s to %s\n", temporary.c_str(), out.c_str());
        return 1;
    }
    std::printf("%s: %zu parts, %zu triangles\n", out.c_str(), assembly.parts.size(), assembly.triangleCount());
    return 0;
}
