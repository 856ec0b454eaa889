"""Writes bottle.obj, graspforge's embedded demo object: a 20 cm bottle as a closed
surface of revolution (metres, +z up, faces outward). Run: python3 make_bottle.py"""
import math

SEGMENTS, RINGS, HEIGHT = 48, 60, 0.20

def radius(t):  # t in [0, 1] from base to mouth
    body, neck = 0.034, 0.013
    if t < 0.55:
        return body
    if t < 0.80:  # shoulder: smooth step from body to neck
        s = (t - 0.55) / 0.25
        return body + (neck - body) * (3 * s * s - 2 * s * s * s)
    return neck

verts = [(0.0, 0.0, 0.0)]  # base centre
for i in range(RINGS + 1):
    t = i / RINGS
    r = radius(t)
    for j in range(SEGMENTS):
        a = 2 * math.pi * j / SEGMENTS
        verts.append((r * math.cos(a), r * math.sin(a), HEIGHT * t))
verts.append((0.0, 0.0, HEIGHT))  # mouth centre (closed cap)
ring = lambda i, j: 2 + i * SEGMENTS + (j % SEGMENTS)  # 1-based OBJ index
faces = []
for j in range(SEGMENTS):
    faces.append((1, ring(0, j + 1), ring(0, j)))
for i in range(RINGS):
    for j in range(SEGMENTS):
        faces.append((ring(i, j), ring(i, j + 1), ring(i + 1, j + 1), ring(i + 1, j)))
top = len(verts)
for j in range(SEGMENTS):
    faces.append((top, ring(RINGS, j), ring(RINGS, j + 1)))
with open("bottle.obj", "w") as f:
    f.write("# graspforge demo object: a 20 cm bottle (metres, +z up). Made by make_bottle.py.\n")
    for v in verts:
        f.write("v %.6f %.6f %.6f\n" % v)
    for face in faces:
        f.write("f " + " ".join(map(str, face)) + "\n")
