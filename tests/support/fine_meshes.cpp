// Finely tessellated test models (see fine_meshes.h).
#include "support/fine_meshes.h"

#include <array>
#include <cmath>
#include <map>
#include <random>

namespace luz::test {

TriangleMesh geodesicSphere(uint32_t levels, float radius, uint32_t material) {
    TriangleMesh m;
    m.name = "geodesic sphere";
    m.material = material;
    const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
    std::vector<glm::vec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    for (auto& p : v) p = glm::normalize(p);
    std::vector<uint32_t> f = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2, 10, 7, 6, 7, 1, 8,
                               3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
    for (uint32_t l = 0; l < levels; ++l) {
        std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
        auto midpoint = [&](uint32_t a, uint32_t b) {
            auto [it, inserted] = mid.try_emplace({std::min(a, b), std::max(a, b)}, uint32_t(v.size()));
            if (inserted) v.push_back(glm::normalize(v[a] + v[b]));
            return it->second;
        };
        std::vector<uint32_t> next;
        for (size_t k = 0; k < f.size(); k += 3) {
            const uint32_t a = f[k], b = f[k + 1], c = f[k + 2];
            const uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
            next.insert(next.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
        }
        f = std::move(next);
    }
    for (auto& p : v) p *= radius;
    m.positions = std::move(v);
    m.indices = std::move(f);
    return m;
}

TriangleMesh fineBox(uint32_t k, float size, bool inward, uint32_t material) {
    TriangleMesh m;
    m.name = "fine box";
    m.material = material;
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> jitter(-0.3f, 0.3f);
    // Face f: a corner and two edge vectors whose cross product points out of the box.
    const glm::vec3 o(0.0f), X(size, 0, 0), Y(0, size, 0), Z(0, 0, size);
    const struct {
        glm::vec3 origin, u, v;
    } faces[6] = {{o, Y, X}, {Z, X, Y}, {o, X, Z}, {Y, Z, X}, {o, Z, Y}, {X, Y, Z}};
    for (const auto& face : faces) {
        const uint32_t base = uint32_t(m.positions.size());
        for (uint32_t j = 0; j <= k; ++j)
            for (uint32_t i = 0; i <= k; ++i) {
                float s = float(i), t = float(j);
                if (i > 0 && i < k && j > 0 && j < k) s += jitter(rng), t += jitter(rng);
                m.positions.push_back(face.origin + face.u * (s / float(k)) + face.v * (t / float(k)));
            }
        auto at = [&](uint32_t i, uint32_t j) { return base + j * (k + 1) + i; };
        for (uint32_t j = 0; j < k; ++j)
            for (uint32_t i = 0; i < k; ++i) {
                const uint32_t a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
                std::array<uint32_t, 6> tris = (i + j) % 2 ? std::array<uint32_t, 6>{a, b, c, a, c, d}
                                                           : std::array<uint32_t, 6>{a, b, d, b, c, d};
                for (size_t q = 0; q < 6; q += 3) {
                    if (inward) m.indices.insert(m.indices.end(), {tris[q], tris[q + 2], tris[q + 1]});
                    else m.indices.insert(m.indices.end(), {tris[q], tris[q + 1], tris[q + 2]});
                }
            }
    }
    return m;
}

Scene sceneOf(std::initializer_list<TriangleMesh> meshes, glm::vec3 rho, glm::vec3 emittedRadiance) {
    Scene s;
    s.source = "generated";
    Material material;
    material.rho = rho;
    material.baseColor = rho;
    material.emittedRadiance = emittedRadiance;
    s.materials.push_back(material);
    for (const auto& m : meshes) {
        s.meshes.push_back(m);
        for (const auto& p : m.positions) s.bounds.extend(p);
    }
    return s;
}

}  // namespace luz::test
