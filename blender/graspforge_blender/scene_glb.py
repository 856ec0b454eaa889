"""Binary glTF read and written as graspforge writes it: the JSON, the BIN chunk, the
nodes' global matrices at rest and at each key of a scene's closing animation.
Only what the add-on needs: float accessors, node TRS or matrices, linear keys."""

import json
import struct

from mathutils import Matrix, Quaternion, Vector

# glTF is Y-up, Blender Z-up: the exporter's and importer's conversion.
BLENDER_TO_GLTF = Matrix(((1, 0, 0, 0), (0, 0, 1, 0), (0, -1, 0, 0), (0, 0, 0, 1)))
GLTF_TO_BLENDER = BLENDER_TO_GLTF.transposed()

_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}


class GlbError(Exception):
    """A file that is not the glTF graspforge writes, said in one line."""


def read_glb(path):
    """(JSON document, BIN chunk bytes) of a .glb."""
    with open(path, "rb") as f:
        data = f.read()
    if len(data) < 20 or data[:4] != b"glTF":
        raise GlbError(f"{path} is not a binary glTF file")
    length, kind = struct.unpack_from("<I4s", data, 12)
    if kind != b"JSON" or 20 + length > len(data):
        raise GlbError(f"{path} has no JSON chunk")
    doc = json.loads(data[20 : 20 + length])
    binary = b""
    at = 20 + length
    if at + 8 <= len(data):
        blen, kind = struct.unpack_from("<I4s", data, at)
        if kind == b"BIN\0":
            binary = data[at + 8 : at + 8 + blen]
    return doc, binary


def write_glb(path, doc, binary):
    """Writes a .glb (the JSON padded with spaces, the BIN chunk with zeros)."""
    text = json.dumps(doc, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 4)
    binary = binary + b"\0" * (-len(binary) % 4)
    doc_len = 12 + 8 + len(text) + (8 + len(binary) if binary else 0)
    with open(path, "wb") as f:
        f.write(struct.pack("<4sII", b"glTF", 2, doc_len))
        f.write(struct.pack("<I4s", len(text), b"JSON") + text)
        if binary:
            f.write(struct.pack("<I4s", len(binary), b"BIN\0") + binary)


def _floats(doc, binary, index):
    a = doc["accessors"][index]
    if a.get("componentType") != 5126:
        raise GlbError("animation keys must be floats")
    view = doc["bufferViews"][a["bufferView"]]
    n = _WIDTH[a["type"]]
    stride = view.get("byteStride", 4 * n)
    base = view.get("byteOffset", 0) + a.get("byteOffset", 0)
    if base + stride * (a["count"] - 1) + 4 * n > len(binary):
        raise GlbError("an accessor runs past the buffer")
    return [struct.unpack_from(f"<{n}f", binary, base + k * stride) for k in range(a["count"])]


def _local(node, override):
    if "matrix" in node and not override:
        m = node["matrix"]
        return Matrix([[m[c * 4 + r] for c in range(4)] for r in range(4)])
    t = override.get("translation", node.get("translation", (0, 0, 0)))
    x, y, z, w = override.get("rotation", node.get("rotation", (0, 0, 0, 1)))
    s = override.get("scale", node.get("scale", (1, 1, 1)))
    return Matrix.Translation(Vector(t)) @ Quaternion((w, x, y, z)).to_matrix().to_4x4() @ Matrix.Diagonal((*s, 1))


def node_globals(doc, overrides):
    """Each node's global matrix, with `overrides` ({node: {path: value}}) over the
    nodes' own translation, rotation and scale."""
    nodes = doc.get("nodes", [])
    parent = {}
    for i, n in enumerate(nodes):
        for c in n.get("children", []):
            parent[c] = i
    out = {}

    def of(i):
        if i not in out:
            local = _local(nodes[i], overrides.get(i, {}))
            p = parent.get(i)
            out[i] = local if p is None else of(p) @ local
        return out[i]

    return [of(i) for i in range(len(nodes))]


def by_name(doc, matrices):
    """{node name: matrix}, the first node of each name."""
    out = {}
    for n, m in zip(doc.get("nodes", []), matrices):
        out.setdefault(n.get("name", ""), m)
    return out


def closing(path):
    """A graspforge scene's closing motion: (key times in seconds, [{node name:
    global matrix relative to the node named `object`} per key])."""
    doc, binary = read_glb(path)
    animations = doc.get("animations", [])
    if not animations:
        raise GlbError(f"{path} has no animation (a rigged graspforge scene is expected)")
    channels = animations[0]["channels"]
    samplers = animations[0]["samplers"]
    times = [t[0] for t in _floats(doc, binary, samplers[channels[0]["sampler"]]["input"])]
    values = []
    for ch in channels:
        s = samplers[ch["sampler"]]
        keys = [t[0] for t in _floats(doc, binary, s["input"])]
        if keys != times:
            raise GlbError("the channels' keys differ (graspforge keys every channel alike)")
        values.append((ch["target"]["node"], ch["target"]["path"], _floats(doc, binary, s["output"])))
    frames = []
    for k in range(len(times)):
        overrides = {}
        for node, what, out in values:
            overrides.setdefault(node, {})[what] = out[k]
        names = by_name(doc, node_globals(doc, overrides))
        obj = names.get("object", Matrix.Identity(4)).inverted()
        frames.append({n: obj @ m for n, m in names.items()})
    return times, frames


def rest(path):
    """{node name: global matrix} of a .glb at its nodes' own transforms."""
    doc, _ = read_glb(path)
    return by_name(doc, node_globals(doc, {}))
