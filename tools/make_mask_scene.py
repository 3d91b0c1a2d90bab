#!/usr/bin/env python3
"""Writes a copy of a glTF scene in which every material is black except the named ones, which
emit 1: rendered with `luz render --direct patch`, its image is a mask of the pixels that see
those materials (directly), for `compare_images --only MASK.exr` / `--except MASK.exr`
(docs/extended_form_factors.md: the room seen in mirror_glass's mirror against the rest).

    python3 tools/make_mask_scene.py scenes/mirror_glass.gltf out/mirror_mask.gltf mirror
"""
import json
import os
import sys


def main(argv):
    if len(argv) < 4:
        sys.stderr.write("usage: make_mask_scene.py SCENE.gltf OUT.gltf MATERIAL [MATERIAL ...]\n")
        return 2
    source, out, names = argv[1], argv[2], set(argv[3:])
    with open(source) as f:
        gltf = json.load(f)
    found = set()
    for material in gltf.get("materials", []):
        pbr = material.setdefault("pbrMetallicRoughness", {})
        pbr["baseColorFactor"] = [0.0, 0.0, 0.0, 1.0]
        pbr["metallicFactor"] = 0.0
        for key in ("baseColorTexture", "metallicRoughnessTexture"):
            pbr.pop(key, None)
        for key in ("extensions", "emissiveFactor", "emissiveTexture"):
            material.pop(key, None)
        if material.get("name") in names:
            material["emissiveFactor"] = [1.0, 1.0, 1.0]
            found.add(material["name"])
    if found != names:
        sys.stderr.write("make_mask_scene.py: %s: no material named %s\n" % (source, ", ".join(sorted(names - found))))
        return 1
    gltf.pop("extensionsUsed", None)
    gltf.pop("extensionsRequired", None)
    # Buffers and images stay where they are: their relative URIs, made relative to OUT's folder.
    base, target = os.path.dirname(os.path.abspath(source)), os.path.dirname(os.path.abspath(out))
    for entry in gltf.get("buffers", []) + gltf.get("images", []):
        uri = entry.get("uri")
        if uri and not uri.startswith("data:"):
            entry["uri"] = os.path.relpath(os.path.join(base, uri), target)
    with open(out, "w") as f:
        json.dump(gltf, f)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
