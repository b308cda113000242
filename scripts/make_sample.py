#!/usr/bin/env python3
"""Generate the bundled samples in assets/samples/ (python3, standard library only).

Each sample is a City4CFD-style closed domain: a box whose faces are grouped into the
patches City4CFD writes, in its order (Terrain, Buildings, Side_1, Back, Side_2, Front,
Top, then surface layers such as Water), with box buildings standing on the terrain.

Everything is built on one axis-aligned grid, so every edge shared by two patches is
the same pair of vertices on both sides: the terrain is triangulated with the building
footprints and the water cut out along grid lines, the building walls start on those
grid edges, and the sides use the terrain's and the top's boundary vertices (no
T-junctions). Faces are oriented so normals point out of the fluid (City4CFD
convention as in ../shared/data/city4cfd: Front at x min = upstream, Back at x max,
Side_1 at y min, Side_2 at y max).

The script checks what it writes -- closed, edge- and vertex-manifold, consistently
oriented, no T-junction, signed volume equal to box minus buildings, Water coplanar
with Terrain -- prints the figures and fails if any check fails.

Usage: python3 scripts/make_sample.py [--out assets/samples]
"""
import argparse
import json
import os
import sys
from collections import defaultdict

GROUP_ORDER = ["Terrain", "Buildings", "Side_1", "Back", "Side_2", "Front", "Top", "Water"]


class Surface:
    def __init__(self):
        self.vertex_index = {}  # (x, y, z) -> 0-based index
        self.vertices = []
        self.faces = defaultdict(list)  # group -> [(i, j, k)]

    def vertex(self, p):
        key = tuple(round(c, 6) for c in p)
        if key not in self.vertex_index:
            self.vertex_index[key] = len(self.vertices)
            self.vertices.append(key)
        return self.vertex_index[key]

    def quad(self, group, corners, outward):
        """Two triangles for a planar quad (corners in cyclic order), oriented so the
        normal points along `outward` (out of the fluid)."""
        a, b, c, d = (self.vertex(p) for p in corners)
        if dot(normal(*(self.vertices[i] for i in (a, b, c))), outward) < 0:
            a, b, c, d = a, d, c, b
        self.faces[group].append((a, b, c))
        self.faces[group].append((a, c, d))


def sub(p, q):
    return (p[0] - q[0], p[1] - q[1], p[2] - q[2])


def cross(u, v):
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


def dot(u, v):
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def normal(p, q, r):
    return cross(sub(q, p), sub(r, p))


def build_domain(xs, ys, zs, buildings, water):
    """xs, ys: grid lines of the ground plan; zs: levels of the side walls (the last is the
    top); buildings: [((x0, x1), (y0, y1), height)]; water: [((x0, x1), (y0, y1))]. Every
    footprint and water bound must be a grid line."""
    s = Surface()
    z0, ztop = zs[0], zs[-1]
    for (x0, x1), (y0, y1), h in buildings:
        assert x0 in xs and x1 in xs and y0 in ys and y1 in ys and z0 < h < ztop
    for (x0, x1), (y0, y1) in water:
        assert x0 in xs and x1 in xs and y0 in ys and y1 in ys

    def inside(rect, x, y):
        (x0, x1), (y0, y1) = rect
        return x0 <= x <= x1 and y0 <= y <= y1

    def cell_owner(i, j):
        cx, cy = (xs[i] + xs[i + 1]) / 2, (ys[j] + ys[j + 1]) / 2
        for b, (fx, fy, h) in enumerate(buildings):
            if inside((fx, fy), cx, cy):
                return ("building", b)
        for w in water:
            if inside(w, cx, cy):
                return ("water", None)
        return ("terrain", None)

    def cell(i, j, z):
        return [(xs[i], ys[j], z), (xs[i + 1], ys[j], z), (xs[i + 1], ys[j + 1], z),
                (xs[i], ys[j + 1], z)]

    down, up = (0, 0, -1), (0, 0, 1)
    nx, ny = len(xs) - 1, len(ys) - 1
    owner = {(i, j): cell_owner(i, j) for i in range(nx) for j in range(ny)}

    # Ground plan: terrain and water cells; building cells get a roof instead.
    for (i, j), (kind, b) in sorted(owner.items(), key=lambda kv: (kv[0][1], kv[0][0])):
        if kind == "terrain":
            s.quad("Terrain", cell(i, j, z0), down)
        elif kind == "water":
            s.quad("Water", cell(i, j, z0), down)

    # Buildings: roof cells at the building height, walls on the footprint outline
    # (every grid edge between a cell of the building and one that is not).
    for b, (fx, fy, h) in enumerate(buildings):
        for (i, j), (kind, ob) in sorted(owner.items(), key=lambda kv: (kv[0][1], kv[0][0])):
            if kind != "building" or ob != b:
                continue
            s.quad("Buildings", cell(i, j, h), down)  # fluid above: normal points down
            for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                if owner.get((i + di, j + dj)) == ("building", b):
                    continue
                if di:
                    x = xs[i + 1] if di > 0 else xs[i]
                    p, q = (x, ys[j]), (x, ys[j + 1])
                else:
                    y = ys[j + 1] if dj > 0 else ys[j]
                    p, q = (xs[i], y), (xs[i + 1], y)
                # The fluid is outside the building, so the wall normal points into it.
                s.quad("Buildings", [(p[0], p[1], z0), (q[0], q[1], z0), (q[0], q[1], h),
                                     (p[0], p[1], h)], (-di, -dj, 0))

    # Domain sides on the same grid lines as terrain and top, levels zs.
    def side(group, fixed_axis, value, lines, outward):
        for a in range(len(lines) - 1):
            for k in range(len(zs) - 1):
                pts = []
                for t, z in ((lines[a], zs[k]), (lines[a + 1], zs[k]), (lines[a + 1], zs[k + 1]),
                             (lines[a], zs[k + 1])):
                    pts.append((value, t, z) if fixed_axis == 0 else (t, value, z))
                s.quad(group, pts, outward)

    side("Side_1", 1, ys[0], xs, (0, -1, 0))
    side("Back", 0, xs[-1], ys, (1, 0, 0))
    side("Side_2", 1, ys[-1], xs, (0, 1, 0))
    side("Front", 0, xs[0], ys, (-1, 0, 0))
    for j in range(ny):
        for i in range(nx):
            s.quad("Top", cell(i, j, ztop), up)
    return s


def check(s, expected_volume, terrain_z):
    """Returns a dict of figures; raises AssertionError when the surface is not a closed,
    consistently oriented 2-manifold of the expected volume."""
    faces = [f for g in GROUP_ORDER for f in s.faces.get(g, [])]
    directed = defaultdict(int)
    for a, b, c in faces:
        assert len({a, b, c}) == 3, "degenerate face"
        for u, v in ((a, b), (b, c), (c, a)):
            directed[(u, v)] += 1
    undirected = defaultdict(int)
    for (u, v), n in directed.items():
        undirected[(min(u, v), max(u, v))] += n
    border = sum(1 for n in undirected.values() if n == 1)
    non_manifold = sum(1 for n in undirected.values() if n > 2)
    inconsistent = sum(1 for (u, v), n in directed.items() if n != 1 or directed.get((v, u)) != 1)
    assert border == 0, f"{border} border edges"
    assert non_manifold == 0, f"{non_manifold} non-manifold edges"
    assert inconsistent == 0, f"{inconsistent} inconsistently oriented edges"

    # Vertex manifoldness: the faces around each vertex form one fan (one cycle).
    around = defaultdict(dict)  # vertex -> {next vertex: following vertex} of its link
    for a, b, c in faces:
        around[a][b] = c
        around[b][c] = a
        around[c][a] = b
    for v, link in around.items():
        start = next(iter(link))
        w, steps = start, 0
        while True:
            w = link[w]
            steps += 1
            if w == start:
                break
            assert steps <= len(link), f"vertex {v + 1}: open link"
        assert steps == len(link), f"vertex {v + 1}: {len(link)} faces in {len(link) // steps} fans"

    # No T-junction: no vertex lies inside an edge it does not end.
    vs = s.vertices
    for (u, v) in undirected:
        p, q = vs[u], vs[v]
        d = sub(q, p)
        dd = dot(d, d)
        for w, r in enumerate(vs):
            if w in (u, v):
                continue
            e = sub(r, p)
            t = dot(e, d) / dd
            if 0 < t < 1 and dot(cross(d, e), cross(d, e)) < 1e-18 * dd * dd:
                raise AssertionError(f"T-junction: vertex {w + 1} inside edge {u + 1}-{v + 1}")

    volume = sum(dot(vs[a], cross(vs[b], vs[c])) for a, b, c in faces) / 6.0
    assert abs(volume - expected_volume) < 1e-6 * expected_volume, \
        f"volume {volume} != {expected_volume}"
    for g in ("Terrain", "Water"):
        for f in s.faces.get(g, []):
            assert all(vs[i][2] == terrain_z for i in f), f"{g} not on the terrain plane"
    euler = len(vs) - len(undirected) + len(faces)
    return {"vertices": len(vs), "triangles": len(faces), "edges": len(undirected),
            "border_edges": border, "non_manifold_edges": non_manifold,
            "inconsistent_edges": inconsistent, "euler_characteristic": euler,
            "signed_volume": volume}


def write_obj(s, path, title):
    """City4CFD layout: a group's new vertices come before its 'g' line, faces may use
    vertices of earlier blocks; 1-based 'f i j k'; 6 decimals."""
    new_index = {}
    lines = [f"# {title}", "# generated by scripts/make_sample.py; do not edit by hand"]
    for g in GROUP_ORDER:
        if not s.faces.get(g):
            continue
        for f in s.faces[g]:
            for i in f:
                if i not in new_index:
                    new_index[i] = len(new_index) + 1
                    x, y, z = s.vertices[i]
                    lines.append(f"v {x:.6f} {y:.6f} {z:.6f}")
        lines.append(f"g {g}")
        for a, b, c in s.faces[g]:
            lines.append(f"f {new_index[a]} {new_index[b]} {new_index[c]}")
    with open(path, "w", newline="\n") as out:
        out.write("\n".join(lines) + "\n")


def write_case(path, case):
    with open(path, "w", newline="\n") as out:
        json.dump(case, out, indent=2)
        out.write("\n")


SAMPLES = {
    "two_buildings": dict(
        title="UrbanVoro sample: 120 x 80 x 40 m domain, two buildings (15 m, 25 m), a water strip",
        xs=[0, 15, 30, 50, 65, 75, 95, 105, 120],
        ys=[0, 15, 30, 50, 60, 70, 80],
        zs=[0, 20, 40],
        buildings=[((30, 50), (30, 50), 15.0), ((75, 95), (15, 50), 25.0)],
        water=[((15, 105), (60, 70))],
        case={
            "//": "Bundled sample (scripts/make_sample.py): a 120 x 80 x 40 m City4CFD-style "
                  "domain with two box buildings and a water strip. Sizing is coarse so that "
                  "refinement is quick; see assets/cases/default.json for every key.",
            "input": "two_buildings.obj",
            "patch_defaults": {"max_triangle_area": 60.0},
            "patches": {
                "// Buildings": "finer on the buildings, where the flow separates",
                "Buildings": {"max_triangle_area": 20.0},
                "// Side_* and Top": "the far field may be coarse",
                "Side_*": {"max_triangle_area": 150.0},
                "Top": {"max_triangle_area": 150.0},
            },
            "interior": {"method": "lattice", "spacing": 8.0},
            "wind": {
                "//": "The simpleFoam case (issue 8): set enabled, or run mesh --wind-case.",
                "enabled": False,
                "flow_direction": [1.0, 0.0, 0.0],
                "reference_speed": 5.0,
                "reference_height": 10.0,
                "roughness_length": 0.1,
                "iterations": 200,
                "patches": {"Water": {"roughness_length": 0.0002}},
            },
        },
    ),
    "single_block": dict(
        title="UrbanVoro sample: 60 x 40 x 30 m domain, one 12 m building",
        xs=[0, 20, 40, 60],
        ys=[0, 15, 25, 40],
        zs=[0, 30],
        buildings=[((20, 40), (15, 25), 12.0)],
        water=[],
        case={
            "//": "Bundled sample (scripts/make_sample.py): the smallest City4CFD-style domain, "
                  "one box building in a 60 x 40 x 30 m box; for GUI and quick tests.",
            "input": "single_block.obj",
            "patch_defaults": {"max_triangle_area": 40.0},
            "patches": {"Buildings": {"max_triangle_area": 10.0}},
            "interior": {"method": "lattice", "spacing": 6.0},
        },
    ),
}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    parser.add_argument("--out", default=os.path.join(root, "assets", "samples"))
    args = parser.parse_args()
    for name, spec in SAMPLES.items():
        s = build_domain(spec["xs"], spec["ys"], spec["zs"], spec["buildings"], spec["water"])
        xs, ys, zs = spec["xs"], spec["ys"], spec["zs"]
        box = (xs[-1] - xs[0]) * (ys[-1] - ys[0]) * (zs[-1] - zs[0])
        built = sum((x1 - x0) * (y1 - y0) * (h - zs[0])
                    for (x0, x1), (y0, y1), h in spec["buildings"])
        figures = check(s, box - built, zs[0])
        folder = os.path.join(args.out, name)
        os.makedirs(folder, exist_ok=True)
        write_obj(s, os.path.join(folder, name + ".obj"), spec["title"])
        write_case(os.path.join(folder, "case.json"), spec["case"])
        groups = ", ".join(f"{g} {len(s.faces[g])}" for g in GROUP_ORDER if s.faces.get(g))
        print(f"{name}: {figures['vertices']} vertices, {figures['triangles']} triangles "
              f"({groups}); {figures['edges']} edges, border {figures['border_edges']}, "
              f"non-manifold {figures['non_manifold_edges']}, inconsistent "
              f"{figures['inconsistent_edges']}, Euler characteristic "
              f"{figures['euler_characteristic']}; signed volume {figures['signed_volume']:.6f} "
              f"= box {box} - buildings {built}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
