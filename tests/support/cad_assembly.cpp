// CAD-like assemblies made on the fly (see cad_assembly.h).
#include "support/cad_assembly.h"

#include <cmath>
#include <numbers>
#include <random>

#include <glm/gtc/matrix_transform.hpp>

namespace luz::test {
namespace {

// std::mt19937's sequence is fixed by the standard (the distributions are not): the same parts
// from the same seed everywhere.
class Random {
public:
    explicit Random(uint32_t seed) : engine_(seed) {}
    float uniform(float lo, float hi) { return lo + (hi - lo) * float(engine_() >> 8) * (1.0f / 16777216.0f); }
    uint32_t below(uint32_t n) { return uint32_t(engine_() % n); }

private:
    std::mt19937 engine_;
};

struct Builder {
    std::vector<glm::vec3> positions;
    std::vector<uint32_t> indices;
    uint32_t add(glm::vec3 p) {
        positions.push_back(p);
        return uint32_t(positions.size() - 1);
    }
    // A planar polygon, counter-clockwise from outside, as a fan from its first corner (its own
    // vertices, as exporters write flat-shaded faces).
    void polygon(std::initializer_list<glm::vec3> corners) {
        const uint32_t first = uint32_t(positions.size());
        for (const glm::vec3& c : corners) add(c);
        for (uint32_t k = 1; k + 1 < corners.size(); ++k) indices.insert(indices.end(), {first, first + k, first + k + 1});
    }
};

void transform(CadPart& part, const glm::mat4& m) {
    for (glm::vec3& p : part.positions) p = glm::vec3(m * glm::vec4(p, 1.0f));
}

CadPart fromBuilder(Builder&& b, std::string name, CadFinish finish) {
    return CadPart{std::move(name), std::move(b.positions), std::move(b.indices), finish};
}

// Axis-aligned box [lo, hi], faces outward (inward: a room).
CadPart boxPart(glm::vec3 lo, glm::vec3 hi, CadFinish finish, std::string name, bool inward = false) {
    Builder b;
    const glm::vec3 c[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z},
                            {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
    const int faces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {3, 7, 6, 2}, {0, 4, 7, 3}, {1, 2, 6, 5}};
    for (const auto& f : faces) {
        if (inward) b.polygon({c[f[0]], c[f[3]], c[f[2]], c[f[1]]});
        else b.polygon({c[f[0]], c[f[1]], c[f[2]], c[f[3]]});
    }
    return fromBuilder(std::move(b), std::move(name), finish);
}

// Cylinder along +y from y0 to y1, `segments` side quads and fan caps from a centre vertex.
CadPart cylinderPart(float radius, float y0, float y1, uint32_t segments, CadFinish finish, std::string name) {
    Builder b;
    auto at = [&](uint32_t k, float y) {
        const float a = 2.0f * std::numbers::pi_v<float> * float(k % segments) / float(segments);
        return glm::vec3(radius * std::cos(a), y, -radius * std::sin(a));  // counter-clockwise seen from +y
    };
    for (uint32_t k = 0; k < segments; ++k) {
        b.polygon({at(k, y0), at(k + 1, y0), at(k + 1, y1), at(k, y1)});
        b.polygon({glm::vec3(0, y1, 0), at(k, y1), at(k + 1, y1)});
        b.polygon({glm::vec3(0, y0, 0), at(k + 1, y0), at(k, y0)});
    }
    return fromBuilder(std::move(b), std::move(name), finish);
}

// Hollow tube along +y: outer and inner walls, annular ends (8 triangles a segment).
CadPart tubePart(float outer, float inner, float y0, float y1, uint32_t segments, CadFinish finish, std::string name) {
    Builder b;
    auto at = [&](float r, uint32_t k, float y) {
        const float a = 2.0f * std::numbers::pi_v<float> * float(k % segments) / float(segments);
        return glm::vec3(r * std::cos(a), y, -r * std::sin(a));
    };
    for (uint32_t k = 0; k < segments; ++k) {
        b.polygon({at(outer, k, y0), at(outer, k + 1, y0), at(outer, k + 1, y1), at(outer, k, y1)});
        b.polygon({at(inner, k + 1, y0), at(inner, k, y0), at(inner, k, y1), at(inner, k + 1, y1)});
        b.polygon({at(inner, k, y1), at(outer, k, y1), at(outer, k + 1, y1), at(inner, k + 1, y1)});
        b.polygon({at(inner, k + 1, y0), at(outer, k + 1, y0), at(outer, k, y0), at(inner, k, y0)});
    }
    return fromBuilder(std::move(b), std::move(name), finish);
}

// L bracket: the profile (0,0) (w,0) (w,t) (t,t) (t,h) (0,h) in x-y, extruded along z over depth.
CadPart bracketPart(float w, float h, float t, float depth, CadFinish finish, std::string name) {
    Builder b;
    const glm::vec2 p[6] = {{0, 0}, {w, 0}, {w, t}, {t, t}, {t, h}, {0, h}};
    auto v = [&](int k, float z) { return glm::vec3(p[k].x, p[k].y, z); };
    for (int k = 0; k < 6; ++k) b.polygon({v(k, depth), v(k, 0), v((k + 1) % 6, 0), v((k + 1) % 6, depth)});
    // Caps: fans from (0,0), which sees every corner of the L; front (z = depth) faces +z.
    for (int k = 1; k + 1 < 6; ++k) {
        b.polygon({v(0, depth), v(k, depth), v(k + 1, depth)});
        b.polygon({v(0, 0), v(k + 1, 0), v(k, 0)});
    }
    return fromBuilder(std::move(b), std::move(name), finish);
}

}  // namespace

size_t CadAssembly::triangleCount() const {
    size_t n = 0;
    for (const CadPart& p : parts) n += p.indices.size() / 3;
    return n;
}

CadAssembly cadAssembly(const CadAssemblyOptions& o) {
    Random rng(o.seed);
    CadAssembly a;
    auto& parts = a.parts;
    const float plateTop = 0.75f, plateX = 1.5f, plateZ = 1.0f;
    if (o.lit) {
        parts.push_back(boxPart({-4, 0, -4}, {4, 4, 4}, CadFinish::wall, "room", true));
        // Light panel pressed against the ceiling (its top face coincident with it).
        parts.push_back(boxPart({-0.75f, 3.96f, -0.75f}, {0.75f, 4.0f, 0.75f}, CadFinish::light, "light_panel"));
    } else {
        parts.push_back(boxPart({-3, -0.05f, -3}, {3, 0, 3}, CadFinish::wall, "ground"));
    }
    // Base plate on four legs standing on the floor (pressed: coincident faces at both ends).
    parts.push_back(boxPart({-plateX, plateTop - 0.05f, -plateZ}, {plateX, plateTop, plateZ}, CadFinish::steel, "base_plate"));
    for (int k = 0; k < 4; ++k) {
        const float x = (k & 1) ? plateX - 0.1f : -plateX + 0.02f, z = (k & 2) ? plateZ - 0.1f : -plateZ + 0.02f;
        parts.push_back(boxPart({x, 0, z}, {x + 0.08f, plateTop - 0.05f, z + 0.08f}, CadFinish::steel, "leg_" + std::to_string(k)));
    }
    // Stations: a block pressed on the plate, a tube on the block, a bracket against its side, a
    // bolt sunk into its top and a box hidden inside it; every station turned about y.
    const float cellX = 2.0f * plateX / float(o.stationsX), cellZ = 2.0f * plateZ / float(o.stationsZ);
    const CadFinish paints[3] = {CadFinish::redPaint, CadFinish::bluePaint, CadFinish::aluminium};
    for (uint32_t i = 0; i < o.stationsX; ++i)
        for (uint32_t j = 0; j < o.stationsZ; ++j) {
            const std::string id = std::to_string(i) + "_" + std::to_string(j);
            const float bx = rng.uniform(0.3f, 0.45f) * cellX, bz = rng.uniform(0.3f, 0.45f) * cellZ;
            const float bh = rng.uniform(0.05f, 0.15f);
            const float angle = rng.below(3) == 0 ? 0.0f : rng.uniform(-0.6f, 0.6f);
            const glm::vec3 centre(-plateX + (float(i) + 0.5f) * cellX, plateTop, -plateZ + (float(j) + 0.5f) * cellZ);
            const glm::mat4 m = glm::rotate(glm::translate(glm::mat4(1.0f), centre), angle, glm::vec3(0, 1, 0));
            std::vector<CadPart> local;
            local.push_back(boxPart({-bx, 0, -bz}, {bx, bh, bz}, paints[rng.below(3)], "block_" + id));
            const float r = 0.8f * std::min(bx, bz);
            local.push_back(tubePart(r, 0.6f * r, bh, bh + rng.uniform(0.1f, 0.3f), o.tubeSegments, CadFinish::aluminium,
                                     "tube_" + id));
            // Bracket: its back (x = 0 face of the profile, turned to face -x) pressed on the block's +x face.
            CadPart bracket = bracketPart(0.06f, rng.uniform(0.06f, 0.14f), 0.012f, 1.6f * bz, CadFinish::steel, "bracket_" + id);
            transform(bracket, glm::translate(glm::mat4(1.0f), glm::vec3(bx, 0, -0.8f * bz)));
            local.push_back(std::move(bracket));
            // Bolt: hex head above the block, shank sunk 2 cm into it, at a corner.
            CadPart bolt = cylinderPart(0.004f, bh - 0.02f, bh + 0.006f, 12, CadFinish::rubber, "bolt_" + id);
            CadPart head = cylinderPart(0.008f, bh + 0.006f, bh + 0.012f, 6, CadFinish::rubber, "bolt_head_" + id);
            bolt.positions.insert(bolt.positions.end(), head.positions.begin(), head.positions.end());
            const uint32_t base = uint32_t(bolt.positions.size() - head.positions.size());
            for (uint32_t v : head.indices) bolt.indices.push_back(base + v);
            transform(bolt, glm::translate(glm::mat4(1.0f), glm::vec3(-0.7f * bx, 0, 0.7f * bz)));
            local.push_back(std::move(bolt));
            local.push_back(boxPart({-0.3f * bx, 0.2f * bh, -0.3f * bz}, {0.3f * bx, 0.6f * bh, 0.3f * bz}, CadFinish::steel,
                                    "insert_" + id));
            for (CadPart& p : local) {
                transform(p, m);
                parts.push_back(std::move(p));
            }
        }
    // Rails between the rows, lying on the plate (pressed) and cutting through the corners of turned blocks.
    for (uint32_t j = 1; j < o.stationsZ; ++j) {
        const float z = -plateZ + float(j) * cellZ;
        parts.push_back(boxPart({-plateX + 0.05f, plateTop, z - 0.01f}, {plateX - 0.05f, plateTop + 0.02f, z + 0.01f},
                                CadFinish::rubber, "rail_" + std::to_string(j)));
    }
    a.camera.eye = {0.0f, 2.3f, 3.4f};
    a.camera.target = {0.0f, 0.7f, 0.0f};
    a.camera.yfov = 0.75f;
    return a;
}

namespace {

struct Look {
    glm::vec3 rho;
    float emitted;
};

Look lookOf(CadFinish f) {
    switch (f) {
        case CadFinish::steel: return {glm::vec3(0.55f, 0.56f, 0.58f), 0.0f};
        case CadFinish::redPaint: return {glm::vec3(0.7f, 0.15f, 0.1f), 0.0f};
        case CadFinish::aluminium: return {glm::vec3(0.8f, 0.8f, 0.82f), 0.0f};
        case CadFinish::rubber: return {glm::vec3(0.05f), 0.0f};
        case CadFinish::bluePaint: return {glm::vec3(0.15f, 0.3f, 0.7f), 0.0f};
        case CadFinish::wall: return {glm::vec3(0.75f), 0.0f};
        case CadFinish::light: return {glm::vec3(0.8f), 1.0f};
    }
    return {glm::vec3(0.5f), 0.0f};
}

Scene sceneWith(const CadAssembly& a, auto materialOf) {
    Scene s;
    s.source = "cad_assembly";
    for (const CadPart& p : a.parts) {
        TriangleMesh m;
        m.name = p.name;
        m.material = uint32_t(s.materials.size());
        m.positions = p.positions;
        m.indices = p.indices;
        Material material = materialOf(p);
        material.name = p.name;
        s.materials.push_back(material);
        for (const auto& q : m.positions) s.bounds.extend(q);
        s.meshes.push_back(std::move(m));
    }
    return s;
}

}  // namespace

std::vector<GltfMesh> cadGltfMeshes(const CadAssembly& a) {
    std::vector<GltfMesh> out;
    for (const CadPart& p : a.parts) {
        GltfMesh m;
        m.positions = p.positions;
        m.indices = p.indices;
        const Look look = lookOf(p.finish);
        m.baseColor = look.rho;
        m.emissive = glm::vec3(look.emitted);
        out.push_back(std::move(m));
    }
    return out;
}

Scene cadScene(const CadAssembly& a) {
    return sceneWith(a, [](const CadPart& p) {
        const Look look = lookOf(p.finish);
        Material m;
        m.baseColor = m.rho = look.rho;
        m.metallic = 0.0f;
        m.emittedRadiance = glm::vec3(look.emitted);
        return m;
    });
}

CadAssemblyOptions smallCadAssemblyOptions() {
    CadAssemblyOptions o;
    o.stationsX = 5;
    o.stationsZ = 3;
    o.tubeSegments = 16;
    return o;
}

Scene cadFurnace(const CadAssembly& a, float rho, float emittedRadiance) {
    return sceneWith(a, [&](const CadPart&) {
        Material m;
        m.baseColor = m.rho = glm::vec3(rho);
        m.metallic = 0.0f;
        m.emittedRadiance = glm::vec3(emittedRadiance);
        return m;
    });
}

}  // namespace luz::test
