#!/usr/bin/env python3
"""Writes the "scenes from the wild" test set (tests/data/wild/*.gltf): small glTF files that each
exercise one thing real exporters produce (strips, fans, sparse and quantized accessors, mirrored
nodes, several scenes, extensions, skins, morph targets, millimetre and kilometre units, no camera,
textures, many small triangles, no lights).

    python3 tools/make_wild_scenes.py [OUT_DIR]      (default: tests/data/wild/)

Standard library only. Most files encode the same lit floor (the reference, floor_list.gltf) in a
different way, so a test can demand the same triangles, patches and image from each. The output is
deterministic: tests/wild_test.cpp regenerates it and compares with the committed files.
"""
import base64
import json
import math
import struct
import sys
import zlib
from pathlib import Path

sys.dont_write_bytecode = True  # nothing written into tools/ when tests run this
sys.path.insert(0, str(Path(__file__).resolve().parent))
import make_scenes  # noqa: E402  (the Cornell box geometry)

FLOAT, SHORT, USHORT, UINT, UBYTE = 5126, 5122, 5123, 5125, 5121
POINTS, LINES, LINE_STRIP, TRIANGLES, STRIP, FAN = 0, 1, 3, 4, 5, 6


def sub(a, b): return [a[i] - b[i] for i in range(3)]
def cross(a, b): return [a[1]*b[2]-a[2]*b[1], a[2]*b[0]-a[0]*b[2], a[0]*b[1]-a[1]*b[0]]
def dot(a, b): return sum(a[i]*b[i] for i in range(3))


class Gltf:
    """A glTF document with one embedded buffer."""

    def __init__(self, generator="luz tools/make_wild_scenes.py"):
        self.blob = bytearray()
        self.doc = {"asset": {"version": "2.0", "generator": generator}, "scene": 0,
                    "scenes": [{"nodes": []}], "nodes": [], "meshes": [], "materials": [],
                    "accessors": [], "bufferViews": [], "buffers": []}

    def view(self, data, target=None, stride=None):
        while len(self.blob) % 4:
            self.blob.append(0)
        v = {"buffer": 0, "byteOffset": len(self.blob), "byteLength": len(data)}
        if stride:
            v["byteStride"] = stride
        if target:
            v["target"] = target
        self.blob.extend(data)
        self.doc["bufferViews"].append(v)
        return len(self.doc["bufferViews"]) - 1

    def accessor(self, values, kind="VEC3", ctype=FLOAT, target=34962, normalized=False, minmax=False,
                 with_view=True):
        width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}[kind]
        flat = [c for v in values for c in (v if isinstance(v, (list, tuple)) else [v])]
        fmt = {FLOAT: "f", SHORT: "h", USHORT: "H", UINT: "I", UBYTE: "B"}[ctype]
        a = {"componentType": ctype, "count": len(flat) // width, "type": kind}
        if with_view:
            data = bytearray()
            elem = struct.calcsize("<" + fmt) * width
            stride = elem if elem % 4 == 0 or target != 34962 else elem + (4 - elem % 4)
            for i in range(0, len(flat), width):
                data += struct.pack(f"<{width}{fmt}", *flat[i:i + width])
                data += b"\0" * (stride - elem)
            a["bufferView"] = self.view(bytes(data), target, stride if stride != elem else None)
        if normalized:
            a["normalized"] = True
        if minmax:
            a["min"] = [min(flat[i::width]) for i in range(width)]
            a["max"] = [max(flat[i::width]) for i in range(width)]
        self.doc["accessors"].append(a)
        return len(self.doc["accessors"]) - 1

    def material(self, name, base=(0.8, 0.8, 0.8), emissive=None, **extra):
        m = {"name": name, "pbrMetallicRoughness": {"baseColorFactor": [*base, 1.0], "metallicFactor": 0.0}}
        if emissive:
            m["emissiveFactor"] = list(emissive)
        m.update(extra)
        self.doc["materials"].append(m)
        return len(self.doc["materials"]) - 1

    def mesh(self, name, primitives, **extra):
        self.doc["meshes"].append({"name": name, "primitives": primitives, **extra})
        return len(self.doc["meshes"]) - 1

    def node(self, root=True, scene=0, **fields):
        self.doc["nodes"].append(fields)
        index = len(self.doc["nodes"]) - 1
        if root:
            self.doc["scenes"][scene]["nodes"].append(index)
        return index

    def extension(self, name, required=False):
        used = self.doc.setdefault("extensionsUsed", [])
        if name not in used:
            used.append(name)
        if required:
            req = self.doc.setdefault("extensionsRequired", [])
            if name not in req:
                req.append(name)

    def write(self, path):
        while len(self.blob) % 4:
            self.blob.append(0)
        self.doc["buffers"] = [{"byteLength": len(self.blob),
                                "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(self.blob)).decode()}]
        for key in ("materials", "accessors", "bufferViews", "meshes"):
            if not self.doc[key]:
                del self.doc[key]
        path.write_text(json.dumps(self.doc, indent=1) + "\n")


# The reference floor: 2 x 2 cells over [-1, 1]^2 at y = 0, front faces up (+Y), vertex (i, j) at
# x = i - 1, z = j - 1, index 3 j + i.
FLOOR_VERTICES = [[i - 1.0, 0.0, j - 1.0] for j in range(3) for i in range(3)]


def floor_triangles():
    tris = []
    for j in range(2):
        for i in range(2):
            a, b, c, d = 3*j + i, 3*j + i + 1, 3*(j+1) + i + 1, 3*(j+1) + i
            tris += [[a, d, b], [b, d, c]]  # counter-clockwise seen from +Y; the strip's diagonals
    return tris


def normal(positions, tri):
    p = [positions[k] for k in tri]
    return cross(sub(p[1], p[0]), sub(p[2], p[0]))


def check_up(positions, tris, what):
    area = 0.0
    for t in tris:
        n = normal(positions, t)
        if n == [0.0, 0.0, 0.0]:
            continue
        assert n[1] > 0 and abs(n[0]) < 1e-9 and abs(n[2]) < 1e-9, f"{what}: triangle {t} faces {n}"
        area += 0.5 * n[1]
    assert abs(area - 4.0) < 1e-9, f"{what}: area {area}"


def expand(mode, seq):
    """Triangles of a strip or fan as glTF 2.0 section 3.7.2.1 numbers them."""
    out = []
    for i in range(len(seq) - 2):
        if mode == STRIP:
            out.append([seq[i], seq[i + 1 + i % 2], seq[i + 2 - i % 2]])
        else:
            out.append([seq[i + 1], seq[i + 2], seq[0]])
    return [t for t in out if len(set(t)) == 3]


def quaternion_x(degrees):
    h = math.radians(degrees) / 2
    return [math.sin(h), 0.0, 0.0, math.cos(h)]


def lit_room(g, scene=0, with_camera=True):
    """The light (0.5 m square at y = 1, facing down, black) and the camera every floor scene shares."""
    light = g.material("light", base=(0, 0, 0), emissive=(1, 1, 1))
    pts = [[-0.25, 1, -0.25], [0.25, 1, -0.25], [0.25, 1, 0.25], [-0.25, 1, 0.25]]
    acc = g.accessor(pts, minmax=True)
    idx = g.accessor([0, 1, 2, 0, 2, 3], "SCALAR", USHORT, 34963)
    assert normal(pts, [0, 1, 2])[1] < 0
    g.node(scene=scene, name="light", mesh=g.mesh("light", [{"attributes": {"POSITION": acc}, "indices": idx,
                                                           "material": light}]))
    if with_camera:
        if "cameras" not in g.doc:
            g.doc["cameras"] = [{"type": "perspective",
                                 "perspective": {"yfov": math.radians(50), "znear": 0.05, "aspectRatio": 1.0}}]
        # At (0, 1.6, 2.6) looking at the origin: pitched down by atan(1.6 / 2.6).
        g.node(scene=scene, name="camera", camera=0, translation=[0.0, 1.6, 2.6],
               rotation=quaternion_x(-math.degrees(math.atan2(1.6, 2.6))))


def floor_list(g, scene=0, base=(0.8, 0.8, 0.8), name="floor"):
    tris = floor_triangles()
    check_up(FLOOR_VERTICES, tris, "list")
    mat = g.material(name, base=base)
    acc = g.accessor(FLOOR_VERTICES, minmax=True)
    idx = g.accessor([k for t in tris for k in t], "SCALAR", USHORT, 34963)
    g.node(scene=scene, name=name, mesh=g.mesh(name, [{"attributes": {"POSITION": acc}, "indices": idx,
                                                       "material": mat}]))
    return mat


def reference(out):
    g = Gltf()
    floor_list(g)
    lit_room(g)
    g.write(out / "floor_list.gltf")


def strip(out):
    # Two rows of the grid, each a strip, joined by repeating the row's last and the next row's
    # first vertex (four degenerate triangles the loader drops).
    seq = []
    for j in range(2):
        row = []
        for i in range(3):
            row += [3*j + i, 3*(j+1) + i]  # lower (-z) vertex first: counter-clockwise from +Y
        if seq:
            seq += [seq[-1], row[0]]
        seq += row
    tris = expand(STRIP, seq)
    check_up(FLOOR_VERTICES, tris, "strip")
    assert len(tris) == 8
    g = Gltf()
    mat = g.material("floor")
    acc = g.accessor(FLOOR_VERTICES, minmax=True)
    idx = g.accessor(seq, "SCALAR", USHORT, 34963)
    g.node(name="floor", mesh=g.mesh("floor", [{"attributes": {"POSITION": acc}, "indices": idx,
                                                "material": mat, "mode": STRIP}]))
    lit_room(g)
    g.write(out / "floor_strip.gltf")


def fan(out):
    # The centre vertex (4) and the ring of the other eight, counter-clockwise from +Y, closed.
    ring = [0, 3, 6, 7, 8, 5, 2, 1]
    seq = [4] + ring + [ring[0]]
    tris = expand(FAN, seq)
    check_up(FLOOR_VERTICES, tris, "fan")
    assert len(tris) == 8
    g = Gltf()
    mat = g.material("floor")
    acc = g.accessor(FLOOR_VERTICES, minmax=True)
    g.node(name="floor", mesh=g.mesh("floor", [{"attributes": {"POSITION": acc},
                                                "indices": g.accessor(seq, "SCALAR", UBYTE, 34963),
                                                "material": mat, "mode": FAN}]))
    lit_room(g)
    g.write(out / "floor_fan.gltf")


def non_indexed(out):
    pts = [FLOOR_VERTICES[k] for t in floor_triangles() for k in t]
    g = Gltf()
    mat = g.material("floor")
    g.node(name="floor", mesh=g.mesh("floor", [{"attributes": {"POSITION": g.accessor(pts, minmax=True)},
                                                "material": mat}]))
    lit_room(g)
    g.write(out / "floor_nonindexed.gltf")


def sparse(out):
    # The dense base lifts the middle row (vertices 3, 4, 5) 1 m up; sparse substitutions put it back.
    base = [list(p) for p in FLOOR_VERTICES]
    for k in (3, 4, 5):
        base[k][1] = 1.0
    g = Gltf()
    mat = g.material("floor")
    acc = g.accessor(base)
    targets = g.view(struct.pack("<3H", 3, 4, 5) + b"\0\0")
    values = g.view(struct.pack("<9f", *[c for k in (3, 4, 5) for c in FLOOR_VERTICES[k]]))
    a = g.doc["accessors"][acc]
    a["sparse"] = {"count": 3, "indices": {"bufferView": targets, "componentType": USHORT},
                   "values": {"bufferView": values}}
    a["min"], a["max"] = [-1.0, 0.0, -1.0], [1.0, 0.0, 1.0]
    idx = g.accessor([k for t in floor_triangles() for k in t], "SCALAR", USHORT, 34963)
    g.node(name="floor", mesh=g.mesh("floor", [{"attributes": {"POSITION": acc}, "indices": idx,
                                                "material": mat}]))
    lit_room(g)
    g.write(out / "floor_sparse.gltf")


def quantized(out):
    # KHR_mesh_quantization: positions as normalized signed shorts, c / 32767 (glTF 2.0 3.11), so
    # -32767, 0, 32767 are exactly -1, 0, 1: the reference floor, with no node transform needed.
    q = [[round(c * 32767) for c in p] for p in FLOOR_VERTICES]
    g = Gltf()
    g.extension("KHR_mesh_quantization", required=True)
    mat = g.material("floor")
    acc = g.accessor(q, "VEC3", SHORT, normalized=True, minmax=True)
    idx = g.accessor([k for t in floor_triangles() for k in t], "SCALAR", USHORT, 34963)
    g.node(name="floor", mesh=g.mesh("floor", [{"attributes": {"POSITION": acc}, "indices": idx, "material": mat}]))
    lit_room(g)
    g.write(out / "floor_quantized.gltf")


def mirrored(out):
    # The floor authored mirrored in x, front faces up, under a node with scale (-1, 1, 1). glTF
    # 2.0 3.7.2.1: a negative determinant makes front faces clockwise, so the world floor is the
    # reference, facing up; a loader that kept counter-clockwise fronts would see it facing down
    # (culled and unlit in the image).
    pts = [[-p[0], p[1], p[2]] for p in FLOOR_VERTICES]
    tris = [[t[0], t[2], t[1]] for t in floor_triangles()]
    assert all(normal(pts, t)[1] > 0 for t in tris)
    g = Gltf()
    mat = g.material("floor")
    acc = g.accessor(pts, minmax=True)
    idx = g.accessor([k for t in tris for k in t], "SCALAR", USHORT, 34963)
    g.node(name="mirror", scale=[-1.0, 1.0, 1.0],
           mesh=g.mesh("floor", [{"attributes": {"POSITION": acc}, "indices": idx, "material": mat}]))
    lit_room(g)
    g.write(out / "floor_mirrored.gltf")


def points_and_lines(out, only=False):
    g = Gltf()
    mat = g.material("floor")
    acc = g.accessor(FLOOR_VERTICES, minmax=True)
    prims = [{"attributes": {"POSITION": acc}, "material": mat, "mode": POINTS},
             {"attributes": {"POSITION": acc}, "material": mat, "mode": LINES,
              "indices": g.accessor([0, 8, 2, 6], "SCALAR", USHORT, 34963)},
             {"attributes": {"POSITION": acc}, "material": mat, "mode": LINE_STRIP,
              "indices": g.accessor([0, 1, 2, 5, 8], "SCALAR", USHORT, 34963)}]
    if not only:
        prims.append({"attributes": {"POSITION": acc}, "material": mat,
                      "indices": g.accessor([k for t in floor_triangles() for k in t], "SCALAR", USHORT, 34963)})
    g.node(name="floor", mesh=g.mesh("floor", prims))
    if not only:
        lit_room(g)
    g.write(out / ("nothing_to_draw.gltf" if only else "floor_points_lines.gltf"))


def two_scenes(out):
    # Scene 0: the reference floor; scene 1 (the file's default): the same floor in red.
    g = Gltf()
    g.doc["scenes"] = [{"name": "grey", "nodes": []}, {"name": "red", "nodes": []}]
    g.doc["scene"] = 1
    floor_list(g, scene=0)
    lit_room(g, scene=0)
    floor_list(g, scene=1, base=(0.8, 0.1, 0.1), name="red floor")
    lit_room(g, scene=1)
    g.write(out / "two_scenes.gltf")


def extensions(out):
    for name, ext in (("draco", "KHR_draco_mesh_compression"), ("meshopt", "EXT_meshopt_compression")):
        g = Gltf()
        floor_list(g)
        lit_room(g)
        g.extension(ext, required=True)
        g.write(out / f"ext_required_{name}.gltf")
    g = Gltf()
    floor_list(g)
    lit_room(g)
    for ext in ("EXT_luz_future_a", "EXT_luz_future_b"):
        g.extension(ext)
    g.doc["materials"][0]["extensions"] = {"EXT_luz_future_a": {"sparkle": 1.0}}
    g.doc["nodes"][0]["extensions"] = {"EXT_luz_future_b": {"wobble": [1, 2]}}
    g.write(out / "ext_optional_unknown.gltf")


def skinned(out):
    # The floor skinned to one joint that is rotated and moved away from its bind pose, in a node
    # translated 5 m: in the bind pose neither matters (the skinned node's transform is ignored).
    g = Gltf()
    mat = g.material("floor")
    acc = g.accessor(FLOOR_VERTICES, minmax=True)
    joints = g.accessor([[0, 0, 0, 0]] * 9, "VEC4", UBYTE)
    weights = g.accessor([[1.0, 0.0, 0.0, 0.0]] * 9, "VEC4")
    idx = g.accessor([k for t in floor_triangles() for k in t], "SCALAR", USHORT, 34963)
    identity = [1.0, 0, 0, 0, 0, 1.0, 0, 0, 0, 0, 1.0, 0, 0, 0, 0, 1.0]
    ibm = g.accessor([identity], "MAT4", target=None)
    joint = g.node(name="joint", translation=[0.0, 3.0, 0.0], rotation=quaternion_x(90))
    g.doc["skins"] = [{"joints": [joint], "inverseBindMatrices": ibm}]
    g.node(name="floor", translation=[5.0, 0.0, 0.0], skin=0,
           mesh=g.mesh("floor", [{"attributes": {"POSITION": acc, "JOINTS_0": joints, "WEIGHTS_0": weights},
                                  "indices": idx, "material": mat}]))
    lit_room(g)
    g.write(out / "floor_skinned.gltf")


def morph(out):
    # A morph target that lifts the floor 0.5 m, at weight 1: the bind pose leaves it out.
    g = Gltf()
    mat = g.material("floor")
    acc = g.accessor(FLOOR_VERTICES, minmax=True)
    lift = g.accessor([[0.0, 0.5, 0.0]] * 9, minmax=True)
    idx = g.accessor([k for t in floor_triangles() for k in t], "SCALAR", USHORT, 34963)
    g.node(name="floor", mesh=g.mesh("floor", [{"attributes": {"POSITION": acc}, "indices": idx, "material": mat,
                                                "targets": [{"POSITION": lift}]}], weights=[1.0]))
    lit_room(g)
    g.write(out / "floor_morph.gltf")


def floor_without_camera(out):
    g = Gltf()
    floor_list(g)
    lit_room(g, with_camera=False)
    g.write(out / "floor_nocamera.gltf")


def png_bytes(width, height, pixel):
    """An 8-bit RGB PNG (no filter, zlib level 9): pixel(x, y) -> (r, g, b)."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff)
    raw = b"".join(b"\0" + bytes(c for x in range(width) for c in pixel(x, y)) for y in range(height))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


CHECK_LIGHT, CHECK_DARK = (255, 255, 255), (64, 64, 64)  # sRGB codes: linear 1 and 0.0513


def checker(n):
    return png_bytes(n, n, lambda x, y: CHECK_LIGHT if (x + y) % 2 == 0 else CHECK_DARK)


def textured_floor(g, texcoords, texture_info, emissive_info=None):
    """A 1 m square floor at y = 0 (front up) with the given TEXCOORD sets and textureInfo."""
    pts = [[-0.5, 0.0, -0.5], [0.5, 0.0, -0.5], [0.5, 0.0, 0.5], [-0.5, 0.0, 0.5]]
    idx = [0, 3, 2, 0, 2, 1]
    assert normal(pts, idx[:3])[1] > 0
    attributes = {"POSITION": g.accessor(pts, minmax=True)}
    for set_index, uv in texcoords.items():
        attributes[f"TEXCOORD_{set_index}"] = g.accessor(uv, "VEC2")
    m = {"name": "checker", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1.0], "metallicFactor": 0.0,
                                                     "baseColorTexture": texture_info}}
    if emissive_info:
        m["emissiveTexture"] = emissive_info
        m["emissiveFactor"] = [1.0, 1.0, 1.0]
    g.doc["materials"].append(m)
    mat = len(g.doc["materials"]) - 1
    g.node(name="floor", mesh=g.mesh("floor", [{"attributes": attributes, "material": mat,
                                                "indices": g.accessor(idx, "SCALAR", USHORT, 34963)}]))


def add_image(g, data):
    g.doc.setdefault("images", []).append({"bufferView": g.view(data), "mimeType": "image/png"})
    g.doc.setdefault("samplers", [{"magFilter": 9728, "minFilter": 9728}])  # NEAREST: crisp checks
    g.doc.setdefault("textures", []).append({"sampler": 0, "source": len(g.doc["images"]) - 1})
    return len(g.doc["textures"]) - 1


def top_light_and_camera(g):
    """A 0.3 m square light 0.8 m above the floor, facing down; a camera 1.5 m up looking straight
    down with a 30-degree field, so the floor fills the image (0.8 m of it across)."""
    light = g.material("light", base=(0, 0, 0), emissive=(1, 1, 1))
    pts = [[-0.15, 0.8, -0.15], [0.15, 0.8, -0.15], [0.15, 0.8, 0.15], [-0.15, 0.8, 0.15]]
    assert normal(pts, [0, 1, 2])[1] < 0
    g.node(name="light", mesh=g.mesh("light", [{"attributes": {"POSITION": g.accessor(pts, minmax=True)},
                                                "indices": g.accessor([0, 1, 2, 0, 2, 3], "SCALAR", USHORT, 34963),
                                                "material": light}]))
    g.doc["cameras"] = [{"type": "perspective", "perspective": {"yfov": math.radians(30), "znear": 0.05,
                                                                "aspectRatio": 1.0}}]
    g.node(name="camera", camera=0, translation=[0.0, 1.5, 0.0], rotation=quaternion_x(-90))


UV_SQUARE = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]


def checker_floor(out):
    # An 8 x 8 checker (1/8 m checks) on TEXCOORD_0 = the floor's unit square.
    g = Gltf()
    textured_floor(g, {0: UV_SQUARE}, {"index": add_image(g, checker(8))})
    top_light_and_camera(g)
    g.write(out / "checker_floor.gltf")


def checker_transformed(out):
    # The same checks from a 4 x 4 checker through KHR_texture_transform (scale 2, offset by two
    # checks), on TEXCOORD_1; TEXCOORD_0 is all zeros, so reading the wrong set shows one colour.
    g = Gltf()
    g.extension("KHR_texture_transform")
    info = {"index": add_image(g, checker(4)), "texCoord": 1,
            "extensions": {"KHR_texture_transform": {"offset": [0.5, 0.5], "scale": [2.0, 2.0]}}}
    textured_floor(g, {0: [[0.0, 0.0]] * 4, 1: UV_SQUARE}, info)
    top_light_and_camera(g)
    g.write(out / "checker_transformed.gltf")


def emissive_checker(out):
    # A floor whose emissiveTexture is the 8 x 8 checker (emissiveFactor 1), no other light.
    g = Gltf()
    tex = add_image(g, checker(8))
    textured_floor(g, {0: UV_SQUARE}, {"index": tex}, emissive_info={"index": tex})
    g.doc["cameras"] = [{"type": "perspective", "perspective": {"yfov": math.radians(30), "znear": 0.05,
                                                                "aspectRatio": 1.0}}]
    g.node(name="camera", camera=0, translation=[0.0, 1.5, 0.0], rotation=quaternion_x(-90))
    g.write(out / "emissive_checker.gltf")


def checker_mirror(out):
    # The checker floor seen in a mirror: a 1 m mirror (metal, base colour 1: k_r = 1, rho = 0) at
    # y = 0.775 facing down, the camera 5 cm above the floor looking straight up (up = +Z), so the
    # floor's mirror image lies 1.5 m away as checker_floor's floor does, with image x along +X and
    # image rows along -Z. The light (0.3 m, facing down) hangs beside the floor at y = 0.5, out of
    # the camera's view directly and in the mirror. Every pixel is a reflection-pass hit.
    g = Gltf()
    textured_floor(g, {0: UV_SQUARE}, {"index": add_image(g, checker(8))})
    mirror = {"name": "mirror", "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0],
                                                         "metallicFactor": 1.0, "roughnessFactor": 0.0}}
    g.doc["materials"].append(mirror)
    y = 0.775
    pts = [[-0.5, y, -0.5], [0.5, y, -0.5], [0.5, y, 0.5], [-0.5, y, 0.5]]
    assert normal(pts, [0, 1, 2])[1] < 0
    g.node(name="mirror", mesh=g.mesh("mirror", [{"attributes": {"POSITION": g.accessor(pts, minmax=True)},
                                                  "indices": g.accessor([0, 1, 2, 0, 2, 3], "SCALAR", USHORT, 34963),
                                                  "material": len(g.doc["materials"]) - 1}]))
    light = g.material("light", base=(0, 0, 0), emissive=(1, 1, 1))
    pts = [[0.55, 0.5, -0.15], [0.85, 0.5, -0.15], [0.85, 0.5, 0.15], [0.55, 0.5, 0.15]]
    assert normal(pts, [0, 1, 2])[1] < 0
    g.node(name="light", mesh=g.mesh("light", [{"attributes": {"POSITION": g.accessor(pts, minmax=True)},
                                                "indices": g.accessor([0, 1, 2, 0, 2, 3], "SCALAR", USHORT, 34963),
                                                "material": light}]))
    g.doc["cameras"] = [{"type": "perspective", "perspective": {"yfov": math.radians(30), "znear": 0.01,
                                                                "aspectRatio": 1.0}}]
    g.node(name="camera", camera=0, translation=[0.0, 0.05, 0.0], rotation=quaternion_x(90))
    g.write(out / "checker_mirror.gltf")


def fine_floor(out, cells=64):
    # The reference floor as a cells x cells grid (2 cells^2 triangles, 3 cm each): far more
    # triangles than a patch budget of a hundred or two, so they must be grouped, not meshed one
    # patch each; the same surface, so the image must stay the reference's.
    pts = [[2.0 * i / cells - 1.0, 0.0, 2.0 * j / cells - 1.0] for j in range(cells + 1) for i in range(cells + 1)]
    tris = []
    for j in range(cells):
        for i in range(cells):
            a, b = (cells + 1) * j + i, (cells + 1) * j + i + 1
            c, d = (cells + 1) * (j + 1) + i + 1, (cells + 1) * (j + 1) + i
            tris += [[a, d, b], [b, d, c]]
    check_up(pts, tris, "fine")
    g = Gltf()
    mat = g.material("floor")
    idx = g.accessor([k for t in tris for k in t], "SCALAR", USHORT, 34963)
    g.node(name="floor", mesh=g.mesh("floor", [{"attributes": {"POSITION": g.accessor(pts, minmax=True)},
                                                "indices": idx, "material": mat}]))
    lit_room(g)
    g.write(out / "floor_fine.gltf")


def quad(g, name, material, pts, facing):
    """One quad (two triangles) whose front faces along `facing`."""
    assert dot(normal(pts, [0, 1, 2]), facing) > 0 and dot(normal(pts, [0, 2, 3]), facing) > 0, name
    return {"attributes": {"POSITION": g.accessor(pts, minmax=True)}, "material": material,
            "indices": g.accessor([0, 1, 2, 0, 2, 3], "SCALAR", USHORT, 34963)}


def box_faces(g, material, lo, hi, inward):
    """The six faces of an axis-aligned box, fronts outwards (or inwards)."""
    prims = []
    for axis in range(3):
        for side, value in ((-1, lo[axis]), (1, hi[axis])):
            u, v = (axis + 1) % 3, (axis + 2) % 3
            pts = []
            for a, b in ((0, 0), (1, 0), (1, 1), (0, 1)):
                p = [0.0, 0.0, 0.0]
                p[axis], p[u], p[v] = value, (lo[u], hi[u])[a], (lo[v], hi[v])[b]
                pts.append(p)
            facing = [0.0, 0.0, 0.0]
            facing[axis] = -side if inward else side
            if dot(normal(pts, [0, 1, 2]), facing) < 0:
                pts.reverse()
            prims.append(quad(g, f"face {axis} {side}", material, pts, facing))
    return prims


def camera_only(g):
    """lit_room's camera without its light."""
    g.doc["cameras"] = [{"type": "perspective",
                         "perspective": {"yfov": math.radians(50), "znear": 0.05, "aspectRatio": 1.0}}]
    g.node(name="camera", camera=0, translation=[0.0, 1.6, 2.6],
           rotation=quaternion_x(-math.degrees(math.atan2(1.6, 2.6))))


def unlit(out):
    # No emitter, no punctual light: the sky lights it. The reference floor with a 0.5 m box
    # (rho 0.8) on it: the box's top sees only sky (B / pi = rho L); the camera's top rows see
    # past the floor (the sky itself, L).
    g = Gltf()
    floor_list(g)
    box = g.material("box")
    g.node(name="box", mesh=g.mesh("box", box_faces(g, box, [-0.25, 0.0, -0.25], [0.25, 0.5, 0.25], inward=False)))
    camera_only(g)
    g.write(out / "unlit_box_on_floor.gltf")
    # A closed room (faces inwards) with nothing lit: no surface sees the sky, black, with a warning.
    g = Gltf()
    room = g.material("room", base=(0.7, 0.7, 0.7))
    g.node(name="room", mesh=g.mesh("room", box_faces(g, room, [-1.0, 0.0, -1.0], [1.0, 2.0, 1.0], inward=True)))
    g.doc["cameras"] = [{"type": "perspective", "perspective": {"yfov": math.radians(60), "znear": 0.05,
                                                                "aspectRatio": 1.0}}]
    g.node(name="camera", camera=0, translation=[0.0, 1.0, 0.8])
    g.write(out / "closed_room_unlit.gltf")
    # The reference floor as a mirror (metal, base colour 1: k_r = 1, rho = 0) under the sky: every
    # reflected ray leaves the scene, so the mirror shows the sky, L.
    g = Gltf()
    mat = floor_list(g)
    g.doc["materials"][mat]["pbrMetallicRoughness"] = {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 1.0,
                                                       "roughnessFactor": 0.0}
    camera_only(g)
    g.write(out / "unlit_mirror.gltf")


class ScaledBuilder(make_scenes.SceneBuilder):
    """make_scenes' builder with every position multiplied by a factor (metres to other units)."""

    def __init__(self, name, factor):
        super().__init__(name)
        self.gltf["asset"]["generator"] = "luz tools/make_wild_scenes.py"
        self.factor = factor

    def triangle_list(self, material, positions, indices):
        super().triangle_list(material, [[c * self.factor for c in p] for p in positions], indices)


def box_in_units(out, suffix, factor):
    """The Cornell box (open towards -Z) without a camera, its lengths in other units."""
    s = ScaledBuilder(f"box_{suffix}", factor)
    white = s.material("white", (0.725, 0.71, 0.68))
    red = s.material("red", (0.63, 0.065, 0.05))
    green = s.material("green", (0.14, 0.45, 0.091))
    light = s.material("light", (0, 0, 0), emissive=(1.0, 12 / 17, 4 / 17), strength=17.0)
    make_scenes.cornell_walls(s, white, red, green)
    s.box(white, make_scenes.mm([[130, 165, 65], [82, 165, 225], [240, 165, 272], [290, 165, 114]]), 0.0)
    y = 548.7
    s.quad(light, make_scenes.mm([[343, y, 227], [343, y, 332], [213, y, 332], [213, y, 227]]),
           towards=[0.278, 0.0, 0.28])
    s.write(out / f"box_{suffix}.gltf")


def main():
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent.parent / "tests" / "data" / "wild"
    out.mkdir(parents=True, exist_ok=True)
    reference(out)
    strip(out)
    fan(out)
    non_indexed(out)
    sparse(out)
    quantized(out)
    mirrored(out)
    points_and_lines(out)
    points_and_lines(out, only=True)
    two_scenes(out)
    extensions(out)
    skinned(out)
    morph(out)
    floor_without_camera(out)
    box_in_units(out, "mm", 1000.0)  # metres to millimetres
    box_in_units(out, "km", 0.001)   # metres to kilometres
    checker_floor(out)
    checker_transformed(out)
    emissive_checker(out)
    checker_mirror(out)
    fine_floor(out)
    unlit(out)


if __name__ == "__main__":
    main()
