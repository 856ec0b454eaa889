#!/usr/bin/env python3
"""Independent check of `graspforge eval --json`, in plain Python (no graspforge code).

    python3 tests/tools/check_eval.py MESH.ply RECORDS.jsonl EVAL_OUTPUT.jsonl

For every printed sensor: the closest point by brute force over every triangle
(Ericson's method, reimplemented), the sign by the exact generalized winding number,
and M again from the printed sensors (gaps in cm, angles in radians, V = 100). Prints
the largest differences. `place` writes records around a mesh:

    python3 tests/tools/check_eval.py place MESH.ply N SEED > RECORDS.jsonl
"""
import json, math, random, struct, sys

def read_ply(path):
    data = open(path, "rb").read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode().splitlines()
    nv = nf = 0
    vprops = []
    cur = None
    for line in header:
        w = line.split()
        if w[:1] == ["element"]:
            cur = w[1]
            if cur == "vertex": nv = int(w[2])
            if cur == "face": nf = int(w[2])
        elif w[:1] == ["property"] and cur == "vertex":
            vprops.append(w[1])
    assert "binary_little_endian" in header[1]
    fmt = {"double": "d", "float": "f"}
    vfmt = "<" + "".join(fmt[t] for t in vprops)
    vsize = struct.calcsize(vfmt)
    off = end
    verts = []
    for i in range(nv):
        verts.append(struct.unpack_from(vfmt, data, off)[:3]); off += vsize
    faces = []
    for i in range(nf):
        n = data[off]; off += 1
        idx = struct.unpack_from("<%di" % n, data, off); off += 4 * n
        for k in range(1, n - 1):
            faces.append((idx[0], idx[k], idx[k + 1]))
    return verts, faces

def sub(a, b): return (a[0]-b[0], a[1]-b[1], a[2]-b[2])
def add(a, b): return (a[0]+b[0], a[1]+b[1], a[2]+b[2])
def mul(a, s): return (a[0]*s, a[1]*s, a[2]*s)
def dot(a, b): return a[0]*b[0]+a[1]*b[1]+a[2]*b[2]
def cross(a, b): return (a[1]*b[2]-a[2]*b[1], a[2]*b[0]-a[0]*b[2], a[0]*b[1]-a[1]*b[0])
def norm(a): return math.sqrt(dot(a, a))
def unit(a): n = norm(a); return mul(a, 1.0 / n)

def closest_on_triangle(p, a, b, c):
    ab, ac, ap = sub(b, a), sub(c, a), sub(p, a)
    d1, d2 = dot(ab, ap), dot(ac, ap)
    if d1 <= 0 and d2 <= 0: return a
    bp = sub(p, b); d3, d4 = dot(ab, bp), dot(ac, bp)
    if d3 >= 0 and d4 <= d3: return b
    vc = d1*d4 - d3*d2
    if vc <= 0 and d1 >= 0 and d3 <= 0: return add(a, mul(ab, d1/(d1-d3)))
    cp = sub(p, c); d5, d6 = dot(ab, cp), dot(ac, cp)
    if d6 >= 0 and d5 <= d6: return c
    vb = d5*d2 - d1*d6
    if vb <= 0 and d2 >= 0 and d6 <= 0: return add(a, mul(ac, d2/(d2-d6)))
    va = d3*d6 - d5*d4
    if va <= 0 and (d4-d3) >= 0 and (d5-d6) >= 0:
        return add(b, mul(sub(c, b), (d4-d3)/((d4-d3)+(d5-d6))))
    den = 1.0/(va+vb+vc)
    return add(a, add(mul(ab, vb*den), mul(ac, vc*den)))

def winding(p, tris):
    total = 0.0
    for a, b, c in tris:
        a, b, c = sub(a, p), sub(b, p), sub(c, p)
        la, lb, lc = norm(a), norm(b), norm(c)
        total += 2*math.atan2(dot(a, cross(b, c)), la*lb*lc + dot(a, b)*lc + dot(a, c)*lb + dot(b, c)*la)
    return total / (4*math.pi)

def rotvec(m):
    # rotation matrix (rows) to axis-angle
    tr = m[0][0]+m[1][1]+m[2][2]
    ang = math.acos(max(-1.0, min(1.0, (tr-1)/2)))
    if ang < 1e-9: return (0.0, 0.0, 0.0)
    ax = (m[2][1]-m[1][2], m[0][2]-m[2][0], m[1][0]-m[0][1])
    return mul(unit(ax), ang)

def place(mesh, n, seed):
    verts, faces = read_ply(mesh)
    rng = random.Random(seed)
    areas = [norm(cross(sub(verts[b], verts[a]), sub(verts[c], verts[a]))) for a, b, c in faces]
    palm = (0.0508, 0.0052, -0.0027)  # the default hand's palm_center at rest
    for i in range(n):
        a, b, c = faces[rng.choices(range(len(faces)), areas)[0]]
        A, B, C = verts[a], verts[b], verts[c]
        u, v = rng.random(), rng.random()
        if u + v > 1: u, v = 1-u, 1-v
        pt = add(A, add(mul(sub(B, A), u), mul(sub(C, A), v)))
        nrm = unit(cross(sub(B, A), sub(C, A)))
        target = add(pt, mul(nrm, 0.011 + 0.02*rng.random()))
        # hand z (back of the hand) along the outward normal: the palm (-z) faces the object.
        z = nrm
        t = unit(cross(z, (0.3, 0.5, 0.8)))
        ang = rng.random()*2*math.pi
        x = add(mul(t, math.cos(ang)), mul(cross(z, t), math.sin(ang)))
        y = cross(z, x)
        m = [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]]
        rp = (dot(m[0], palm), dot(m[1], palm), dot(m[2], palm))
        flex = rng.random()*0.9
        posture = []
        for j in range(15):
            if j < 12: posture += [0.0, flex, 0.0]
            else: posture += [0.0, 0.0, 0.0]
        rec = {"hand": "default-right", "posture": posture,
               "wrist": {"rotation": list(rotvec(m)), "translation": list(sub(target, rp))}}
        print(json.dumps(rec))

def check(mesh, out):
    verts, faces = read_ply(mesh)
    tris = [(verts[a], verts[b], verts[c]) for a, b, c in faces]
    worst = {"closest_point_m": 0.0, "abs_signed_distance_m": 0.0, "M_relative": 0.0}
    signs = sign_skipped = grasps = 0
    for line in open(out):
        g = json.loads(line); grasps += 1
        gaps, pen = [], []
        for s in g["sensors"]:
            p = tuple(s["center"])
            ranked = sorted((norm(sub(q, p)), q) for q in (closest_on_triangle(p, *t) for t in tris))
            d, best = ranked[0]
            off = norm(sub(best, tuple(s["closest_point"])))
            if off > 1e-6 and ranked[1][0] - d < 1e-8:
                # Two triangles equally close to f32 precision: the printed point must lie
                # on the surface (on the other triangle) at the same distance.
                q = tuple(s["closest_point"])
                on_surface = min(norm(sub(closest_on_triangle(q, *t), q)) for t in tris)
                assert on_surface < 1e-6 and abs(norm(sub(q, p)) - d) < 1e-6, (p, q, on_surface)
                worst["ties"] = worst.get("ties", 0) + 1
            else:
                worst["closest_point_m"] = max(worst["closest_point_m"], off)
            worst["abs_signed_distance_m"] = max(worst["abs_signed_distance_m"], abs(abs(s["signed_distance"]) - d))
            w = winding(p, tris)
            if abs(w - 0.5) > 0.3 and d > 1e-5:
                signs += 1
                assert (s["signed_distance"] < 0) == (w > 0.5), (p, s["signed_distance"], w)
            else:
                sign_skipped += 1
            gaps.append(max(0.0, s["signed_distance"] - s["radius"]))
            pen.append(s["signed_distance"] < 0)
        total = g["metric"]["joint_limit"]
        for i, j in g["pairs"]:
            si, sj = g["sensors"][i], g["sensors"][j]
            line_ = sub(tuple(sj["closest_point"]), tuple(si["closest_point"]))
            if norm(line_) < 1e-6:
                ai = aj = math.pi/2
            else:
                u = unit(line_)
                ai = math.acos(max(-1, min(1, -dot(tuple(si["normal"]), u))))
                aj = math.acos(max(-1, min(1, dot(tuple(sj["normal"]), u))))
            total += (gaps[i] + gaps[j])*100 + ai + aj + 100*(pen[i] + pen[j])
        worst["M_relative"] = max(worst["M_relative"], abs(total - g["metric"]["total"]) / max(1.0, total))
    print(json.dumps({"grasps": grasps, "signs_checked": signs, "signs_ambiguous_skipped": sign_skipped, **worst}))

if __name__ == "__main__":
    if sys.argv[1] == "place":
        place(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]))
    else:
        check(sys.argv[1], sys.argv[3])
