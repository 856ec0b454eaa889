#!/usr/bin/env python3
"""Household shapes that are not in the repository, for checking grasps on objects the
project has never seen (plain Python, no dependencies):

    python3 tests/tools/shapes.py OUT_DIR

writes mug.obj (a closed cylinder with a ring handle overlapping it), bottle.obj (a
revolved body, shoulder and neck), ball.obj (an icosphere), box.obj, torus.obj and
handle.obj (a bar on two posts over a plate, as a drawer pull), all closed, in metres, +z up.
"""
import math, os, sys


def write_obj(path, verts, faces):
    with open(path, "w") as f:
        for v in verts:
            f.write("v %.6f %.6f %.6f\n" % v)
        for t in faces:
            f.write("f %d %d %d\n" % tuple(i + 1 for i in t))


def revolve(profile, n=48, offset=(0.0, 0.0, 0.0)):
    """A closed surface of revolution about z from (r, z) points, bottom to top, each
    end on the axis (r = 0)."""
    verts, faces = [], []
    ox, oy, oz = offset
    rings = []
    for r, z in profile:
        if r == 0.0:
            verts.append((ox, oy, oz + z))
            rings.append([len(verts) - 1])
        else:
            ring = []
            for k in range(n):
                a = 2 * math.pi * k / n
                verts.append((ox + r * math.cos(a), oy + r * math.sin(a), oz + z))
                ring.append(len(verts) - 1)
            rings.append(ring)
    for lo, hi in zip(rings, rings[1:]):
        if len(lo) == 1:
            for k in range(n):
                faces.append((lo[0], hi[(k + 1) % n], hi[k]))
        elif len(hi) == 1:
            for k in range(n):
                faces.append((lo[k], lo[(k + 1) % n], hi[0]))
        else:
            for k in range(n):
                a, b, c, d = lo[k], lo[(k + 1) % n], hi[(k + 1) % n], hi[k]
                faces.append((a, b, c))
                faces.append((a, c, d))
    return verts, faces


def torus(R, r, n=48, m=24, centre=(0.0, 0.0, 0.0), axis="z"):
    verts, faces = [], []
    for i in range(n):
        u = 2 * math.pi * i / n
        for j in range(m):
            v = 2 * math.pi * j / m
            x = (R + r * math.cos(v)) * math.cos(u)
            y = (R + r * math.cos(v)) * math.sin(u)
            z = r * math.sin(v)
            if axis == "y":
                x, y, z = x, z, y
            verts.append((centre[0] + x, centre[1] + y, centre[2] + z))
    for i in range(n):
        for j in range(m):
            a = i * m + j
            b = ((i + 1) % n) * m + j
            c = ((i + 1) % n) * m + (j + 1) % m
            d = i * m + (j + 1) % m
            t = [(a, b, c), (a, c, d)]
            if axis == "y":
                t = [(x, z, y) for x, y, z in t]
            faces.extend(t)
    return verts, faces


def merge(*parts):
    verts, faces = [], []
    for v, f in parts:
        base = len(verts)
        verts.extend(v)
        faces.extend(tuple(i + base for i in t) for t in f)
    return verts, faces


def icosphere(r, levels=3):
    t = (1 + 5 ** 0.5) / 2
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
         (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
         (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5),
         (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    norm = lambda p: tuple(c / math.sqrt(sum(x * x for x in p)) for c in p)
    v = [norm(p) for p in v]
    for _ in range(levels):
        mid = {}
        def m(a, b):
            k = (min(a, b), max(a, b))
            if k not in mid:
                v.append(norm(tuple((v[a][i] + v[b][i]) / 2 for i in range(3))))
                mid[k] = len(v) - 1
            return mid[k]
        nf = []
        for a, b, c in f:
            ab, bc, ca = m(a, b), m(b, c), m(c, a)
            nf += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        f = nf
    return [tuple(r * c for c in p) for p in v], f


def box(hx, hy, hz):
    v = [(sx * hx, sy * hy, sz * hz) for sz in (-1, 1) for sy in (-1, 1) for sx in (-1, 1)]
    q = lambda a, b, c, d: [(a, b, c), (a, c, d)]
    f = q(0, 2, 3, 1) + q(4, 5, 7, 6) + q(0, 1, 5, 4) + q(2, 6, 7, 3) + q(0, 4, 6, 2) + q(1, 3, 7, 5)
    return v, f


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    # Mug: body 8 cm across, 10 cm tall; a ring handle on its side, overlapping it.
    body = revolve([(0.0, 0.0), (0.04, 0.0), (0.04, 0.10), (0.0, 0.10)])
    handle = torus(0.028, 0.007, centre=(0.045, 0.0, 0.05), axis="y")
    write_obj(os.path.join(out, "mug.obj"), *merge(body, handle))
    # Bottle: 7 cm body, a shoulder, a 2.6 cm neck; 22 cm tall.
    write_obj(os.path.join(out, "bottle.obj"), *revolve(
        [(0.0, 0.0), (0.035, 0.0), (0.035, 0.15), (0.025, 0.175), (0.013, 0.19), (0.013, 0.22), (0.0, 0.22)]))
    write_obj(os.path.join(out, "ball.obj"), *icosphere(0.035))
    write_obj(os.path.join(out, "box.obj"), *box(0.035, 0.025, 0.06))
    write_obj(os.path.join(out, "torus.obj"), *torus(0.045, 0.015))
    # A drawer pull: a 14 cm bar, 2.4 cm thick, 5 cm off a base plate on two posts.
    bar = revolve([(0.0, -0.07), (0.012, -0.07), (0.012, 0.07), (0.0, 0.07)])
    bar = ([(x, z, y + 0.05) for x, y, z in bar[0]], [(a, c, b) for a, b, c in bar[1]])
    post_a = revolve([(0.0, 0.0), (0.008, 0.0), (0.008, 0.055), (0.0, 0.055)], offset=(0.0, -0.055, 0.0))
    post_b = revolve([(0.0, 0.0), (0.008, 0.0), (0.008, 0.055), (0.0, 0.055)], offset=(0.0, 0.055, 0.0))
    plate = box(0.015, 0.08, 0.004)
    write_obj(os.path.join(out, "handle.obj"), *merge(bar, post_a, post_b, plate))
    print("wrote mug, bottle, ball, box, torus and handle to", out)


if __name__ == "__main__":
    main()
