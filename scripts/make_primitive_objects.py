#!/usr/bin/env python3
"""Writes the meshes of tactex's primitive objects (can, box, power_drill).

For each object it writes, under data/objects/<name>/:
  mesh.obj          the estimator's mesh: a union of closed, outward-facing primitives
                    (boxes and faceted cylinders) in one `o` group. The primitives may
                    overlap or abut; the signed distance field takes its sign from a
                    winding-number vote, so interior faces do not flip it.
  convex_parts.obj  the same primitives, one `o part_<i>` group each: every part is a closed
                    convex polytope, and together they cover the mesh. MuJoCo collides them.

Frame and units (docs/objects.md): metres; the object frame has z up, the object rests on
z = 0, and the origin is at the centre of its footprint on the table.

Dependency-free (Python 3 standard library only). Run from anywhere:
  python3 scripts/make_primitive_objects.py [--out DIR]
Each primitive is checked before writing: every edge is shared by exactly two triangles in
opposite directions (closed, consistently wound), the enclosed volume is positive (normals
point outward), and every vertex lies behind every face plane (convex).
"""

import argparse
import math
import os
import sys

# A cylinder's side is a regular polygon with this many sides; its vertices lie on the
# nominal radius (the facets are inside it by r * (1 - cos(pi / n)), 0.16 mm for the can).
CYLINDER_SIDES = 32


class Shell:
    """A closed triangle mesh: vertices (x, y, z) and counter-clockwise triangles."""

    def __init__(self, name, vertices, triangles):
        self.name = name
        self.vertices = vertices
        self.triangles = triangles


def box(name, x_range, y_range, z_range):
    """An axis-aligned box [x0, x1] x [y0, y1] x [z0, z1]."""
    (x0, x1), (y0, y1), (z0, z1) = x_range, y_range, z_range
    vertices = [(x, y, z) for z in (z0, z1) for y in (y0, y1) for x in (x0, x1)]
    # Vertex i has x = bit 0, y = bit 1, z = bit 2. Counter-clockwise seen from outside.
    triangles = [
        (0, 2, 1), (1, 2, 3),  # z0 (bottom, normal -z)
        (4, 5, 6), (5, 7, 6),  # z1 (top, +z)
        (0, 1, 4), (1, 5, 4),  # y0 (-y)
        (2, 6, 3), (3, 6, 7),  # y1 (+y)
        (0, 4, 2), (2, 4, 6),  # x0 (-x)
        (1, 3, 5), (3, 7, 5),  # x1 (+x)
    ]
    return Shell(name, vertices, triangles)


def cylinder(name, axis, center, radius, start, end, sides=CYLINDER_SIDES):
    """A faceted cylinder along `axis` ('x' or 'z') from `start` to `end` along it.

    `center` is the axis's position in the other two coordinates: (y, z) for an x axis,
    (x, y) for a z axis. The caps are fans around a centre vertex.
    """
    if axis == "z":
        def point(along, u, v):
            return (center[0] + u, center[1] + v, along)
    elif axis == "x":
        def point(along, u, v):
            return (along, center[0] + u, center[1] + v)
    else:
        raise ValueError("axis must be 'x' or 'z'")
    ring = [(radius * math.cos(2 * math.pi * k / sides), radius * math.sin(2 * math.pi * k / sides))
            for k in range(sides)]
    vertices = [point(start, u, v) for u, v in ring] + [point(end, u, v) for u, v in ring]
    low_center, high_center = 2 * sides, 2 * sides + 1
    vertices += [point(start, 0.0, 0.0), point(end, 0.0, 0.0)]
    triangles = []
    for k in range(sides):
        a, b = k, (k + 1) % sides
        # (u, v, along) is right-handed for both axes ((y, z, x) and (x, y, z)), so a ring
        # counter-clockwise in (u, v) faces +along.
        triangles.append((a, b, sides + b))
        triangles.append((a, sides + b, sides + a))
        triangles.append((low_center, b, a))
        triangles.append((high_center, sides + a, sides + b))
    return Shell(name, vertices, triangles)


def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def volume_and_centroid(shell):
    """Signed volume and volume centroid by the divergence theorem."""
    volume = 0.0
    moment = [0.0, 0.0, 0.0]
    for i, j, k in shell.triangles:
        a, b, c = shell.vertices[i], shell.vertices[j], shell.vertices[k]
        v = _dot(a, _cross(b, c)) / 6.0
        volume += v
        for axis in range(3):
            moment[axis] += v * (a[axis] + b[axis] + c[axis]) / 4.0
    return volume, tuple(m / volume for m in moment)


def check_shell(shell):
    """Raises ValueError unless the shell is closed, outward-facing and convex."""
    directed = {}
    for t in shell.triangles:
        for e in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            directed[e] = directed.get(e, 0) + 1
    for (a, b), count in directed.items():
        if count != 1 or directed.get((b, a), 0) != 1:
            raise ValueError(f"{shell.name}: edge {a}-{b} is not shared by exactly two "
                             "consistently wound triangles")
    volume, _ = volume_and_centroid(shell)
    if volume <= 0.0:
        raise ValueError(f"{shell.name}: volume {volume} is not positive (inward normals?)")
    for i, j, k in shell.triangles:
        a = shell.vertices[i]
        normal = _cross(_sub(shell.vertices[j], a), _sub(shell.vertices[k], a))
        length = math.sqrt(_dot(normal, normal))
        if length < 1e-12:
            raise ValueError(f"{shell.name}: degenerate triangle {i} {j} {k}")
        for p in shell.vertices:
            if _dot(normal, _sub(p, a)) / length > 1e-9:
                raise ValueError(f"{shell.name}: not convex (a vertex is in front of a face)")


def write_obj(path, groups, header):
    """Writes groups [(group name, [shells])] as an OBJ with one `o` per group."""
    lines = [f"# {line}" for line in header]
    offset = 1
    for group_name, shells in groups:
        lines.append(f"o {group_name}")
        for shell in shells:
            for vertex in shell.vertices:
                # Round first so that -0.0 and 1e-18 print as 0.000000.
                x, y, z = (round(c, 9) + 0.0 for c in vertex)
                lines.append(f"v {x:.6f} {y:.6f} {z:.6f}")
        base = offset
        for shell in shells:
            for i, j, k in shell.triangles:
                lines.append(f"f {base + i} {base + j} {base + k}")
            base += len(shell.vertices)
        offset = base
    with open(path, "w", encoding="ascii") as out:
        out.write("\n".join(lines) + "\n")


def can():
    # A soup can (YCB's tomato soup can is 0.068 m across and 0.102 m tall).
    return [cylinder("can", "z", (0.0, 0.0), 0.034, 0.0, 0.10)]


def long_box():
    # A long box lying on one long face: 0.30 m along x, 0.06 m across y, 0.10 m tall.
    return [box("box", (-0.15, 0.15), (-0.03, 0.03), (0.0, 0.10))]


def power_drill():
    # A cordless drill standing on its battery pack, barrel toward +x. The handle stands on
    # the battery's top face (abutting) and reaches 1 cm into the barrel; the chuck abuts
    # the barrel's front face; the trigger reaches 3 mm into the handle's front.
    return [
        box("battery", (-0.05, 0.05), (-0.04, 0.04), (0.0, 0.08)),
        cylinder("handle", "z", (0.0, 0.0), 0.02, 0.08, 0.20),
        cylinder("barrel", "x", (0.0, 0.22), 0.03, -0.05, 0.13),
        cylinder("chuck", "x", (0.0, 0.22), 0.022, 0.13, 0.18),
        box("trigger", (0.015, 0.032), (-0.007, 0.007), (0.148, 0.172)),
    ]


OBJECTS = {"can": can, "box": long_box, "power_drill": power_drill}


def main():
    repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=os.path.join(repo, "data", "objects"),
                        help="folder that holds one subfolder per object (default: data/objects)")
    args = parser.parse_args()
    for name, build in OBJECTS.items():
        shells = build()
        for shell in shells:
            check_shell(shell)
        folder = os.path.join(args.out, name)
        os.makedirs(folder, exist_ok=True)
        header = [f"{name}: written by scripts/make_primitive_objects.py; do not edit by hand.",
                  "Metres; object frame z up, resting on z = 0, origin at the footprint's centre."]
        write_obj(os.path.join(folder, "mesh.obj"), [("mesh", shells)],
                  header + ["The estimator's mesh: a union of closed primitives (" +
                            ", ".join(s.name for s in shells) + ")."])
        write_obj(os.path.join(folder, "convex_parts.obj"),
                  [(f"part_{i}", [s]) for i, s in enumerate(shells)],
                  header + ["Convex parts for collision, one `o` group each: " +
                            ", ".join(f"part_{i} = {s.name}" for i, s in enumerate(shells)) +
                            "."])
        # Summary: the union's volume counts overlaps twice, so it is only reported per part.
        lo = [min(v[a] for s in shells for v in s.vertices) for a in range(3)]
        hi = [max(v[a] for s in shells for v in s.vertices) for a in range(3)]
        print(f"{name}: {len(shells)} parts, bounds x [{lo[0]:.3f}, {hi[0]:.3f}] "
              f"y [{lo[1]:.3f}, {hi[1]:.3f}] z [{lo[2]:.3f}, {hi[2]:.3f}] m")
        for shell in shells:
            volume, centroid = volume_and_centroid(shell)
            print(f"  {shell.name}: volume {volume * 1e6:.1f} cm^3, centroid "
                  f"({centroid[0]:.4f}, {centroid[1]:.4f}, {centroid[2]:.4f}) m")
    return 0


if __name__ == "__main__":
    sys.exit(main())
