#!/usr/bin/env python3
"""Writes the glTF scenes luz ships (scenes/*.gltf), so each is reproducible from the repo.

    python3 tools/make_scenes.py [OUT_DIR]      (default: scenes/)

Geometry is written as counter-clockwise triangles whose front faces point where light should
leave them (into a room, out of a block); the script checks each quad's winding against a point
it must face away from (or towards) and flips it if needed.
"""
import base64
import json
import math
import struct
import sys
from pathlib import Path

MM = 0.001  # Cornell data is in millimetres; glTF in metres.


def sub(a, b): return [a[i] - b[i] for i in range(3)]
def cross(a, b): return [a[1]*b[2]-a[2]*b[1], a[2]*b[0]-a[0]*b[2], a[0]*b[1]-a[1]*b[0]]
def dot(a, b): return sum(a[i]*b[i] for i in range(3))
def centroid(pts): return [sum(p[i] for p in pts) / len(pts) for i in range(3)]


class SceneBuilder:
    def __init__(self, name):
        self.name = name
        self.blob = bytearray()
        self.gltf = {"asset": {"version": "2.0", "generator": "luz tools/make_scenes.py"},
                     "scene": 0, "scenes": [{"name": name, "nodes": []}], "nodes": [],
                     "meshes": [], "materials": [], "accessors": [], "bufferViews": [],
                     "buffers": []}
        self.extensions = set()
        self.groups = {}  # material index -> (positions, indices)

    def material(self, name, base=(1, 1, 1), metallic=0.0, roughness=1.0, emissive=None,
                 strength=1.0, transmission=0.0, ior=None, double_sided=False):
        m = {"name": name, "pbrMetallicRoughness": {
            "baseColorFactor": [*base, 1.0], "metallicFactor": metallic, "roughnessFactor": roughness}}
        if double_sided:
            m["doubleSided"] = True
        ext = {}
        if emissive is not None:
            m["emissiveFactor"] = list(emissive)
            if strength != 1.0:
                ext["KHR_materials_emissive_strength"] = {"emissiveStrength": strength}
        if transmission > 0:
            ext["KHR_materials_transmission"] = {"transmissionFactor": transmission}
        if ior is not None:
            ext["KHR_materials_ior"] = {"ior": ior}
        if ext:
            m["extensions"] = ext
            self.extensions.update(ext.keys())
        self.gltf["materials"].append(m)
        return len(self.gltf["materials"]) - 1

    def triangle_list(self, material, positions, indices, normals=None):
        """Triangles of one material; with normals (one unit vector per position) they go into a
        primitive of their own with a NORMAL attribute (curved surfaces: shading normals)."""
        pos, idx, nrm = self.groups.setdefault((material, normals is not None), ([], [], []))
        base = len(pos)
        pos.extend(positions)
        if normals is not None:
            nrm.extend(normals)
        idx.extend(base + i for i in indices)

    def quad(self, material, pts, away_from=None, towards=None):
        """A planar-ish quad, corners in order around it, front face away from a point."""
        pts = [list(p) for p in pts]
        n = cross(sub(pts[1], pts[0]), sub(pts[2], pts[0]))
        c = centroid(pts)
        if away_from is not None and dot(n, sub(c, away_from)) < 0:
            pts.reverse()
        if towards is not None and dot(n, sub(towards, c)) < 0:
            pts.reverse()
        self.triangle_list(material, pts, [0, 1, 2, 0, 2, 3])

    def box(self, material, top, bottom_y):
        """A block from its four top corners (mm), walls down to bottom_y; faces point out."""
        bottom = [[p[0], bottom_y, p[2]] for p in top]
        inside = centroid(top + bottom)
        self.quad(material, top, away_from=inside)
        for k in range(4):
            a, b = k, (k + 1) % 4
            self.quad(material, [bottom[a], bottom[b], top[b], top[a]], away_from=inside)

    def sphere(self, material, centre, radius, stacks=16, slices=32):
        """A UV sphere with its exact normals (the unit radius vector) at every vertex, so that
        a renderer that interpolates them shades it smooth rather than as a polyhedron."""
        pos, idx, nrm = [], [], []
        for i in range(stacks + 1):
            theta = math.pi * i / stacks
            for j in range(slices + 1):
                phi = 2 * math.pi * j / slices
                n = [math.sin(theta) * math.cos(phi), math.cos(theta), math.sin(theta) * math.sin(phi)]
                nrm.append(n)
                pos.append([centre[k] + radius * n[k] for k in range(3)])
        for i in range(stacks):
            for j in range(slices):
                a = i * (slices + 1) + j
                b = a + slices + 1
                # counter-clockwise seen from outside
                if i != 0:
                    idx += [a, a + 1, b]
                if i != stacks - 1:
                    idx += [a + 1, b + 1, b]
        self.triangle_list(material, pos, idx, normals=nrm)

    def camera(self, name, position, yfov_deg, look_along_plus_z, aspect=None):
        cam = {"type": "perspective", "perspective": {"yfov": math.radians(yfov_deg), "znear": 0.01}}
        if aspect:
            cam["perspective"]["aspectRatio"] = aspect
        self.gltf.setdefault("cameras", []).append(cam)
        node = {"name": name, "camera": len(self.gltf["cameras"]) - 1, "translation": list(position)}
        if look_along_plus_z:
            node["rotation"] = [0.0, 1.0, 0.0, 0.0]  # glTF cameras look down -Z: turn 180 about Y
        self._add_node(node)

    def light(self, name, kind, position, color, intensity, target=None, inner_deg=None, outer_deg=None,
              range_m=None):
        """A KHR_lights_punctual light at a node; spot and directional lights shine towards target."""
        ext = self.gltf.setdefault("extensions", {}).setdefault("KHR_lights_punctual", {"lights": []})
        light = {"name": name, "type": kind, "color": list(color), "intensity": intensity}
        if kind == "spot":
            light["spot"] = {"innerConeAngle": math.radians(inner_deg), "outerConeAngle": math.radians(outer_deg)}
        if range_m is not None:
            light["range"] = range_m
        ext["lights"].append(light)
        self.extensions.add("KHR_lights_punctual")
        node = {"name": name, "translation": list(position),
                "extensions": {"KHR_lights_punctual": {"light": len(ext["lights"]) - 1}}}
        if target is not None:  # rotate the light's -Z onto the direction to target
            d = sub(target, position)
            d = [c / math.sqrt(dot(d, d)) for c in d]
            a = [0.0, 0.0, -1.0]
            axis = cross(a, d)
            c = dot(a, d)
            if c < -0.999999:
                node["rotation"] = [1.0, 0.0, 0.0, 0.0]
            else:
                w = 1.0 + c
                q = [axis[0], axis[1], axis[2], w]
                norm = math.sqrt(sum(x * x for x in q))
                node["rotation"] = [x / norm for x in q]
        self._add_node(node)

    def _add_node(self, node):
        self.gltf["nodes"].append(node)
        self.gltf["scenes"][0]["nodes"].append(len(self.gltf["nodes"]) - 1)

    def _view(self, data, target):
        while len(self.blob) % 4:
            self.blob.append(0)
        self.gltf["bufferViews"].append({"buffer": 0, "byteOffset": len(self.blob),
                                         "byteLength": len(data), "target": target})
        self.blob.extend(data)
        return len(self.gltf["bufferViews"]) - 1

    def write(self, path):
        for (material, curved), (pos, idx, nrm) in self.groups.items():
            flat = [c for p in pos for c in p]
            pv = self._view(struct.pack(f"<{len(flat)}f", *flat), 34962)
            lo = [min(p[i] for p in pos) for i in range(3)]
            hi = [max(p[i] for p in pos) for i in range(3)]
            acc = self.gltf["accessors"]
            acc.append({"bufferView": pv, "componentType": 5126, "count": len(pos),
                        "type": "VEC3", "min": lo, "max": hi})
            attributes = {"POSITION": len(acc) - 1}
            if curved:
                flat = [c for n in nrm for c in n]
                nv = self._view(struct.pack(f"<{len(flat)}f", *flat), 34962)
                acc.append({"bufferView": nv, "componentType": 5126, "count": len(nrm), "type": "VEC3"})
                attributes["NORMAL"] = len(acc) - 1
            iv = self._view(struct.pack(f"<{len(idx)}I", *idx), 34963)
            acc.append({"bufferView": iv, "componentType": 5125, "count": len(idx), "type": "SCALAR"})
            name = self.gltf["materials"][material]["name"]
            self.gltf["meshes"].append({"name": name, "primitives": [
                {"attributes": attributes, "indices": len(acc) - 1,
                 "material": material, "mode": 4}]})
            self._add_node({"name": name, "mesh": len(self.gltf["meshes"]) - 1})
        self.gltf["buffers"].append({"byteLength": len(self.blob),
            "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(self.blob)).decode()})
        if self.extensions:
            self.gltf["extensionsUsed"] = sorted(self.extensions)
        path.write_text(json.dumps(self.gltf, indent=1) + "\n")


def mm(points): return [[c * MM for c in p] for p in points]


def cornell_walls(s, white, red, green, back=None):
    """The Cornell Program of Computer Graphics "Cornell Box" measured data (mm); back: the back
    wall's material (white when None)."""
    room_centre = [278 * MM, 274.4 * MM, 279.6 * MM]
    s.quad(white, mm([[552.8, 0, 0], [0, 0, 0], [0, 0, 559.2], [549.6, 0, 559.2]]), towards=room_centre)
    s.quad(white, mm([[556.0, 548.8, 0], [556.0, 548.8, 559.2], [0, 548.8, 559.2], [0, 548.8, 0]]), towards=room_centre)
    s.quad(white if back is None else back, mm([[549.6, 0, 559.2], [0, 0, 559.2], [0, 548.8, 559.2], [556.0, 548.8, 559.2]]),
           towards=room_centre)
    s.quad(green, mm([[0, 0, 559.2], [0, 0, 0], [0, 548.8, 0], [0, 548.8, 559.2]]), towards=room_centre)
    s.quad(red, mm([[552.8, 0, 0], [549.6, 0, 559.2], [556.0, 548.8, 559.2], [556.0, 548.8, 0]]), towards=room_centre)


def cornell_box(out):
    s = SceneBuilder("cornell_box")
    white = s.material("white", (0.725, 0.71, 0.68))
    red = s.material("red", (0.63, 0.065, 0.05))
    green = s.material("green", (0.14, 0.45, 0.091))
    # Radiance (17, 12, 4) with glTF's emissiveFactor in [0, 1]: factor * strength 17. The light is
    # black (rho 0) so a pixel that sees it reads exactly L_e.
    light = s.material("light", (0, 0, 0), emissive=(1.0, 12 / 17, 4 / 17), strength=17.0)
    cornell_walls(s, white, red, green)
    blocks = [  # short block, tall block: top corners (mm) and height
        ([[130, 165, 65], [82, 165, 225], [240, 165, 272], [290, 165, 114]], 0),
        ([[423, 330, 247], [265, 330, 296], [314, 330, 456], [472, 330, 406]], 0)]
    for top, bottom in blocks:
        s.box(white, mm(top), bottom * MM)
    y = 548.7  # 0.1 mm below the ceiling, facing down
    s.quad(light, mm([[343, y, 227], [343, y, 332], [213, y, 332], [213, y, 227]]),
           towards=[0.278, 0.0, 0.28])
    s.camera("cornell_camera", [0.278, 0.273, -0.800], 39.3077, look_along_plus_z=True, aspect=1.0)
    s.write(out / "cornell_box.gltf")


def furnace(out, rho):
    """A closed unit cube whose every inner face emits radiance 1 and reflects rho."""
    s = SceneBuilder(f"furnace_{round(rho * 100)}")
    m = s.material("wall", (rho, rho, rho), emissive=(1.0, 1.0, 1.0))
    c = [0.5, 0.5, 0.5]
    for axis in range(3):
        for side in (0.0, 1.0):
            pts = []
            for (u, v) in [(0, 0), (1, 0), (1, 1), (0, 1)]:
                p = [0.0, 0.0, 0.0]
                p[axis] = side
                p[(axis + 1) % 3] = u
                p[(axis + 2) % 3] = v
                pts.append(p)
            s.quad(m, pts, towards=c)
    s.camera("inside", [0.5, 0.5, 0.9], 60.0, look_along_plus_z=False, aspect=1.0)
    s.write(out / f"furnace_{round(rho * 100)}.gltf")


def mirror_glass(out):
    """The Cornell room with a mirror on the back wall and a glass sphere, for the ray pass."""
    s = SceneBuilder("mirror_glass")
    white = s.material("white", (0.725, 0.71, 0.68))
    red = s.material("red", (0.63, 0.065, 0.05))
    green = s.material("green", (0.14, 0.45, 0.091))
    light = s.material("light", (0, 0, 0), emissive=(1.0, 12 / 17, 4 / 17), strength=17.0)
    mirror = s.material("mirror", (0.95, 0.95, 0.95), metallic=1.0, roughness=0.0)
    glass = s.material("glass", (1.0, 1.0, 1.0), metallic=0.0, roughness=0.0, transmission=1.0, ior=1.5)
    cornell_walls(s, white, red, green)
    s.box(white, mm([[130, 165, 65], [82, 165, 225], [240, 165, 272], [290, 165, 114]]), 0.0)
    z = 559.0  # 0.2 mm in front of the back wall
    s.quad(mirror, mm([[380, 120, z], [520, 120, z], [520, 420, z], [380, 420, z]]), towards=[0.278, 0.27, 0.0])
    s.sphere(glass, [0.390, 0.110, 0.260], 0.100, stacks=32, slices=64)
    y = 548.7
    s.quad(light, mm([[343, y, 227], [343, y, 332], [213, y, 332], [213, y, 227]]), towards=[0.278, 0.0, 0.28])
    s.camera("front", [0.278, 0.273, -0.800], 39.3077, look_along_plus_z=True, aspect=1.0)
    s.write(out / "mirror_glass.gltf")


def mirror_cornell(out):
    """The Cornell box with its back wall a mirror (k_r 0.95): light through the mirror in the
    radiosity (extended form factors, issue 19)."""
    s = SceneBuilder("mirror_cornell")
    white = s.material("white", (0.725, 0.71, 0.68))
    red = s.material("red", (0.63, 0.065, 0.05))
    green = s.material("green", (0.14, 0.45, 0.091))
    light = s.material("light", (0, 0, 0), emissive=(1.0, 12 / 17, 4 / 17), strength=17.0)
    mirror = s.material("mirror", (0.95, 0.95, 0.95), metallic=1.0, roughness=0.0)
    cornell_walls(s, white, red, green, back=mirror)
    blocks = [
        ([[130, 165, 65], [82, 165, 225], [240, 165, 272], [290, 165, 114]], 0),
        ([[423, 330, 247], [265, 330, 296], [314, 330, 456], [472, 330, 406]], 0)]
    for top, bottom in blocks:
        s.box(white, mm(top), bottom * MM)
    y = 548.7
    s.quad(light, mm([[343, y, 227], [343, y, 332], [213, y, 332], [213, y, 227]]), towards=[0.278, 0.0, 0.28])
    s.camera("cornell_camera", [0.278, 0.273, -0.800], 39.3077, look_along_plus_z=True, aspect=1.0)
    s.write(out / "mirror_cornell.gltf")


def mirror_room_walls(s, white, red, green, mirror):
    """The closed 1 m room of the mirror-lit scenes, every face facing in, the ceiling a mirror."""
    room = [0.5, 0.5, 0.5]
    s.quad(white, [[0, 0, 0], [1, 0, 0], [1, 0, 1], [0, 0, 1]], towards=room)   # floor
    s.quad(mirror, [[0, 1, 0], [1, 1, 0], [1, 1, 1], [0, 1, 1]], towards=room)  # ceiling: the mirror
    s.quad(white, [[0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], towards=room)   # back
    s.quad(white, [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], towards=room)   # front (closed)
    s.quad(red, [[0, 0, 0], [0, 0, 1], [0, 1, 1], [0, 1, 0]], towards=room)     # left
    s.quad(green, [[1, 0, 0], [1, 0, 1], [1, 1, 1], [1, 1, 0]], towards=room)   # right


def mirror_lit_room(out):
    """A closed 1 m room lit only through a mirror: the ceiling is a mirror (k_r 0.95), the light a
    20 cm panel at 0.6 m facing up at it, over a 40 cm baffle that hides it from the floor. The floor
    sees the light only in the mirror (issue 19)."""
    s = SceneBuilder("mirror_lit_room")
    white = s.material("white", (0.75, 0.75, 0.75))
    red = s.material("red", (0.63, 0.065, 0.05))
    green = s.material("green", (0.14, 0.45, 0.091))
    mirror = s.material("mirror", (0.95, 0.95, 0.95), metallic=1.0, roughness=0.0)
    light = s.material("light", (0, 0, 0), emissive=(1.0, 1.0, 1.0), strength=20.0)
    mirror_room_walls(s, white, red, green, mirror)
    # The light panel facing up (its back is black: one-sided, nothing emitted downwards) and the
    # baffle 1 mm under it, facing down, white.
    y = 0.6
    s.quad(light, [[0.4, y, 0.4], [0.6, y, 0.4], [0.6, y, 0.6], [0.4, y, 0.6]], towards=[0.5, 1.0, 0.5])
    s.quad(white, [[0.3, y - 0.001, 0.3], [0.7, y - 0.001, 0.3], [0.7, y - 0.001, 0.7], [0.3, y - 0.001, 0.7]],
           towards=[0.5, 0.0, 0.5])
    s.camera("inside", [0.5, 0.45, 0.02], 80.0, look_along_plus_z=True, aspect=1.0)
    s.write(out / "mirror_lit_room.gltf")


def mirror_point_light(out):
    """A closed 1 m room lit only by a point light, which the floor sees only in the mirror ceiling
    (k_r 0.9): a 40 cm baffle 1 cm under the light (one-sided, facing down) hides it from the floor
    and the lower walls; the walls above the baffle see it directly (issue 19 item 5)."""
    s = SceneBuilder("mirror_point_light")
    white = s.material("white", (0.75, 0.75, 0.75))
    red = s.material("red", (0.63, 0.065, 0.05))
    green = s.material("green", (0.14, 0.45, 0.091))
    mirror = s.material("mirror", (0.9, 0.9, 0.9), metallic=1.0, roughness=0.0)
    mirror_room_walls(s, white, red, green, mirror)
    y = 0.6
    s.quad(white, [[0.3, y - 0.01, 0.3], [0.7, y - 0.01, 0.3], [0.7, y - 0.01, 0.7], [0.3, y - 0.01, 0.7]],
           towards=[0.5, 0.0, 0.5])
    # I in W/sr: 4 pi I = 2.5 W.
    s.light("bulb", "point", [0.5, y, 0.5], (1.0, 1.0, 1.0), 0.2)
    s.camera("inside", [0.5, 0.45, 0.02], 80.0, look_along_plus_z=True, aspect=1.0)
    s.write(out / "mirror_point_light.gltf")


def glass_pane(out):
    """A closed 1 m room whose ceiling light reaches most of the floor through a glass pane (a
    closed 1 cm slab, 80 x 80 cm, 30 cm under the ceiling, ior 1.5, a faint blue tint): Fresnel
    reflection at each face sends some light back up, the rest is transmitted and tinted (issue 19
    item 3). The pane's faces face out of the slab, so light crosses two interfaces (air to glass to
    air), the case the extended form factors' reciprocity holds for."""
    s = SceneBuilder("glass_pane")
    white = s.material("white", (0.75, 0.75, 0.75))
    red = s.material("red", (0.63, 0.065, 0.05))
    green = s.material("green", (0.14, 0.45, 0.091))
    glass = s.material("glass", (0.9, 0.95, 1.0), metallic=0.0, roughness=0.0, transmission=1.0, ior=1.5)
    light = s.material("light", (0, 0, 0), emissive=(1.0, 1.0, 1.0), strength=15.0)
    room = [0.5, 0.5, 0.5]
    s.quad(white, [[0, 0, 0], [1, 0, 0], [1, 0, 1], [0, 0, 1]], towards=room)   # floor
    s.quad(white, [[0, 1, 0], [1, 1, 0], [1, 1, 1], [0, 1, 1]], towards=room)   # ceiling
    s.quad(white, [[0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], towards=room)   # back
    s.quad(white, [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], towards=room)   # front (closed)
    s.quad(red, [[0, 0, 0], [0, 0, 1], [0, 1, 1], [0, 1, 0]], towards=room)     # left
    s.quad(green, [[1, 0, 0], [1, 0, 1], [1, 1, 1], [1, 1, 0]], towards=room)   # right
    y = 0.9999  # 0.1 mm below the ceiling, facing down
    s.quad(light, [[0.4, y, 0.4], [0.6, y, 0.4], [0.6, y, 0.6], [0.4, y, 0.6]], towards=[0.5, 0.0, 0.5])
    top = [[0.1, 0.71, 0.1], [0.9, 0.71, 0.1], [0.9, 0.71, 0.9], [0.1, 0.71, 0.9]]
    s.box(glass, top, 0.70)
    s.quad(glass, [[p[0], 0.70, p[2]] for p in top], away_from=[0.5, 0.705, 0.5])
    s.camera("inside", [0.5, 0.45, 0.02], 80.0, look_along_plus_z=True, aspect=1.0)
    s.write(out / "glass_pane.gltf")


def point_lights(out):
    """The Cornell room lit only by punctual lights: a point light under the ceiling and a spot light
    aimed at the tall block; a mirror sphere shows their highlights."""
    s = SceneBuilder("point_lights")
    white = s.material("white", (0.725, 0.71, 0.68))
    red = s.material("red", (0.63, 0.065, 0.05))
    green = s.material("green", (0.14, 0.45, 0.091))
    chrome = s.material("chrome", (0.9, 0.9, 0.9), metallic=1.0, roughness=0.1)
    cornell_walls(s, white, red, green)
    s.box(white, mm([[130, 165, 65], [82, 165, 225], [240, 165, 272], [290, 165, 114]]), 0.0)
    s.box(white, mm([[423, 330, 247], [265, 330, 296], [314, 330, 456], [472, 330, 406]]), 0.0)
    s.sphere(chrome, [0.160, 0.245, 0.170], 0.080, stacks=32, slices=64)
    # A mirror on the back wall where the camera sees the point light's reflection (its highlight).
    mirror = s.material("mirror", (0.95, 0.95, 0.95), metallic=1.0, roughness=0.05)
    z = 559.0  # 0.2 mm in front of the back wall
    s.quad(mirror, mm([[190, 300, z], [370, 300, z], [370, 470, z], [190, 470, z]]), towards=[0.278, 0.27, 0.0])
    # I in W/sr: 4 pi I is about the Cornell light's flux (pi L_e A, 0.73 W in red).
    s.light("bulb", "point", [0.278, 0.420, 0.280], (1.0, 0.85, 0.6), 0.06)
    s.light("spot", "spot", [0.080, 0.480, 0.020], (0.8, 0.9, 1.0), 0.35, target=[0.370, 0.200, 0.350],
            inner_deg=12.0, outer_deg=22.0)
    s.camera("front", [0.278, 0.273, -0.800], 39.3077, look_along_plus_z=True, aspect=1.0)
    s.write(out / "point_lights.gltf")


def hard_light(out):
    """Where hemicubes struggle: a small bright light 2 cm above the floor, beside a slab that hovers
    1.5 cm over the floor (a thin gap the light shines into), and a tall block 1 cm from a wall.
    A 1 m room open at the front (z = 0), camera outside. Metres."""
    s = SceneBuilder("hard_light")
    white = s.material("white", (0.75, 0.75, 0.75))
    red = s.material("red", (0.63, 0.065, 0.05))
    green = s.material("green", (0.14, 0.45, 0.091))
    # A 4 cm cube emitting radiance 40 from all six faces (about the Cornell light's power); black,
    # so its pixels read L_e.
    light = s.material("light", (0, 0, 0), emissive=(1.0, 1.0, 1.0), strength=40.0)
    room = [0.5, 0.5, 0.5]
    s.quad(white, [[0, 0, 0], [1, 0, 0], [1, 0, 1], [0, 0, 1]], towards=room)  # floor
    s.quad(white, [[0, 1, 0], [1, 1, 0], [1, 1, 1], [0, 1, 1]], towards=room)  # ceiling
    s.quad(white, [[0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], towards=room)  # back
    s.quad(red, [[0, 0, 0], [0, 0, 1], [0, 1, 1], [0, 1, 0]], towards=room)    # left
    s.quad(green, [[1, 0, 0], [1, 0, 1], [1, 1, 1], [1, 1, 0]], towards=room)  # right
    # The slab: 50 x 40 x 2 cm, its underside 1.5 cm above the floor (a box with a bottom face).
    top = [[0.30, 0.035, 0.30], [0.80, 0.035, 0.30], [0.80, 0.035, 0.70], [0.30, 0.035, 0.70]]
    s.box(white, top, 0.015)
    s.quad(white, [[p[0], 0.015, p[2]] for p in top], away_from=[0.55, 0.5, 0.5])
    # The tall block, 1 cm from the right wall.
    s.box(white, [[0.79, 0.6, 0.72], [0.99, 0.6, 0.72], [0.99, 0.6, 0.92], [0.79, 0.6, 0.92]], 0.0)
    # The light cube, 2 cm above the floor and 4 cm from the slab's edge.
    cube = [[0.22, 0.06, 0.48], [0.26, 0.06, 0.48], [0.26, 0.06, 0.52], [0.22, 0.06, 0.52]]
    s.box(light, cube, 0.02)
    s.quad(light, [[p[0], 0.02, p[2]] for p in cube], away_from=[0.24, 0.04, 0.5])
    s.camera("front", [0.5, 0.45, -1.25], 40.0, look_along_plus_z=True, aspect=1.0)
    s.write(out / "hard_light.gltf")


def contacts(out):
    """Surfaces that meet or cross, for the light-leak tests (Baum et al. 1991): a closed 1 m room
    with a ceiling light, a block standing on the floor (open at the bottom, like the Cornell
    blocks), and a wall (a closed 2 cm slab) that passes up through the ceiling. The block's
    footprint and the wall's lines through the ceiling are placed off the multiples of 0.1 m, so a
    uniform mesh's patches straddle them."""
    s = SceneBuilder("contacts")
    white = s.material("white", (0.7, 0.7, 0.7))
    light = s.material("light", (0, 0, 0), emissive=(1.0, 1.0, 1.0), strength=10.0)
    centre = [0.5, 0.5, 0.5]
    for axis in range(3):
        for side in (0.0, 1.0):
            pts = []
            for (u, v) in [(0, 0), (1, 0), (1, 1), (0, 1)]:
                p = [0.0, 0.0, 0.0]
                p[axis] = side
                p[(axis + 1) % 3] = u
                p[(axis + 2) % 3] = v
                pts.append(p)
            s.quad(white, pts, towards=centre)
    # The block: footprint x 0.23 .. 0.47, z 0.57 .. 0.81, 0.3 m tall.
    s.box(white, [[0.23, 0.3, 0.57], [0.47, 0.3, 0.57], [0.47, 0.3, 0.81], [0.23, 0.3, 0.81]], 0.0)
    # The wall: x 0.56 .. 0.93, z 0.36 .. 0.38, y 0.53 up to 1.24 (0.24 m above the ceiling).
    wall_top = [[0.56, 1.24, 0.36], [0.93, 1.24, 0.36], [0.93, 1.24, 0.38], [0.56, 1.24, 0.38]]
    s.box(white, wall_top, 0.53)
    s.quad(white, [[p[0], 0.53, p[2]] for p in wall_top], towards=[0.7, 0.0, 0.37])
    y = 0.9999  # 0.1 mm below the ceiling, facing down
    s.quad(light, [[0.38, y, 0.42], [0.62, y, 0.42], [0.62, y, 0.62], [0.38, y, 0.62]], towards=[0.5, 0.0, 0.5])
    s.camera("inside", [0.5, 0.5, 0.02], 80.0, look_along_plus_z=True, aspect=1.0)
    s.write(out / "contacts.gltf")


def main():
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent.parent / "scenes"
    out.mkdir(parents=True, exist_ok=True)
    cornell_box(out)
    for rho in (0.5, 0.9, 0.99):
        furnace(out, rho)
    mirror_glass(out)
    mirror_cornell(out)
    mirror_lit_room(out)
    mirror_point_light(out)
    glass_pane(out)
    point_lights(out)
    hard_light(out)
    contacts(out)


if __name__ == "__main__":
    main()
