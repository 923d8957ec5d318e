#!/usr/bin/env python3
"""Writes the meshes of tactex's primitive objects (can, box, power_drill, tea_box, cup,
giant_teacup, pitcher, cooler, bottle, soap_bottle).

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
    """A faceted cylinder along `axis` ('x', 'y' or 'z') from `start` to `end` along it.

    `center` is the axis's position in the other two coordinates: (y, z) for an x axis,
    (x, z) for a y axis, (x, y) for a z axis. The caps are fans around a centre vertex.
    """
    if axis == "z":
        def point(along, u, v):
            return (center[0] + u, center[1] + v, along)
    elif axis == "x":
        def point(along, u, v):
            return (along, center[0] + u, center[1] + v)
    elif axis == "y":
        # (u, v, along) = (z, x, y) keeps the frame right-handed.
        def point(along, u, v):
            return (center[0] + v, along, center[1] + u)
    else:
        raise ValueError("axis must be 'x', 'y' or 'z'")
    ring = [(radius * math.cos(2 * math.pi * k / sides), radius * math.sin(2 * math.pi * k / sides))
            for k in range(sides)]
    vertices = [point(start, u, v) for u, v in ring] + [point(end, u, v) for u, v in ring]
    low_center, high_center = 2 * sides, 2 * sides + 1
    vertices += [point(start, 0.0, 0.0), point(end, 0.0, 0.0)]
    triangles = []
    for k in range(sides):
        a, b = k, (k + 1) % sides
        # (u, v, along) is right-handed for every axis ((y, z, x), (z, x, y), (x, y, z)), so
        # a ring counter-clockwise in (u, v) faces +along.
        triangles.append((a, b, sides + b))
        triangles.append((a, sides + b, sides + a))
        triangles.append((low_center, b, a))
        triangles.append((high_center, sides + a, sides + b))
    return Shell(name, vertices, triangles)


def prism(name, polygon, z0, z1):
    """A convex polygon [(x, y), ...], counter-clockwise seen from +z, extruded from z0 to z1."""
    n = len(polygon)
    vertices = [(x, y, z0) for x, y in polygon] + [(x, y, z1) for x, y in polygon]
    triangles = []
    for k in range(n):
        a, b = k, (k + 1) % n
        triangles.append((a, b, n + b))
        triangles.append((a, n + b, n + a))
    for k in range(1, n - 1):
        triangles.append((0, k + 1, k))          # bottom, facing -z
        triangles.append((n, n + k, n + k + 1))  # top, facing +z
    return Shell(name, vertices, triangles)


def ellipse(center, semi_x, semi_y, sides=CYLINDER_SIDES):
    """A regular polygon inscribed in the ellipse with these semi-axes, counter-clockwise."""
    return [(center[0] + semi_x * math.cos(2 * math.pi * k / sides),
             center[1] + semi_y * math.sin(2 * math.pi * k / sides)) for k in range(sides)]


def frustum(name, center, r0, r1, z0, z1, sides=CYLINDER_SIDES):
    """A faceted truncated cone about the vertical through `center` (x, y): radius r0 at z0
    and r1 at z1. Convex for any two positive radii."""
    ring = [(math.cos(2 * math.pi * k / sides), math.sin(2 * math.pi * k / sides))
            for k in range(sides)]
    vertices = ([(center[0] + r0 * c, center[1] + r0 * s, z0) for c, s in ring] +
                [(center[0] + r1 * c, center[1] + r1 * s, z1) for c, s in ring])
    triangles = []
    for k in range(sides):
        a, b = k, (k + 1) % sides
        triangles.append((a, b, sides + b))
        triangles.append((a, sides + b, sides + a))
    for k in range(1, sides - 1):
        triangles.append((0, k + 1, k))
        triangles.append((sides, sides + k, sides + k + 1))
    return Shell(name, vertices, triangles)


def ring(name, center, r_in, r_out, z0, z1, segments):
    """A tube wall about the vertical through `center` as `segments` convex prisms, each an
    annular sector whose arcs are replaced by chords (a concave shape needs one convex part
    per piece, or MuJoCo's convex hull would fill the inside). The outer chords lie on the
    nominal circle at their ends; the inner chords are r_in at their ends."""
    shells = []
    for k in range(segments):
        a0 = 2 * math.pi * k / segments
        a1 = 2 * math.pi * (k + 1) / segments
        polygon = [(center[0] + r_out * math.cos(a0), center[1] + r_out * math.sin(a0)),
                   (center[0] + r_out * math.cos(a1), center[1] + r_out * math.sin(a1)),
                   (center[0] + r_in * math.cos(a1), center[1] + r_in * math.sin(a1)),
                   (center[0] + r_in * math.cos(a0), center[1] + r_in * math.sin(a0))]
        shells.append(prism(f"{name}_{k}", polygon, z0, z1))
    return shells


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
                # Nine decimals (1 nm) keep the faces of a cone or an oval prism planar and
                # the parts convex to well under a micrometre once read back. Round first
                # so that -0.0 and 1e-18 print as 0.000000000.
                x, y, z = (round(c, 9) + 0.0 for c in vertex)
                lines.append(f"v {x:.9f} {y:.9f} {z:.9f}")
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


def tea_box():
    # A box of 25 tea bags lying on a long face: 0.135 m along x, 0.063 m across y, 0.072 m
    # tall (a Twinings box of 25 is about 13.5 x 6.3 x 7.2 cm).
    return [box("tea_box", (-0.0675, 0.0675), (-0.0315, 0.0315), (0.0, 0.072))]


def cup():
    # A small porcelain cup with a handle on its +y side: 0.066 m across, 0.10 m tall, walls
    # 4 mm, bottom 6 mm. The wall is 16 convex sectors so that MuJoCo keeps the inside open;
    # the handle is a C of three boxes whose arms reach 2 mm into the wall, leaving an
    # opening 2.2 cm deep and 4.4 cm tall.
    return ([cylinder("bottom", "z", (0.0, 0.0), 0.033, 0.0, 0.006)] +
            ring("wall", (0.0, 0.0), 0.029, 0.033, 0.0, 0.10, 16) +
            [box("handle_top", (-0.006, 0.006), (0.031, 0.063), (0.073, 0.085)),
             box("handle_bottom", (-0.006, 0.006), (0.031, 0.063), (0.017, 0.029)),
             box("handle_grip", (-0.006, 0.006), (0.055, 0.063), (0.017, 0.085))])


def giant_teacup():
    # A giant (novelty) teacup: 0.15 m across, 0.09 m tall, walls 5 mm, bottom 8 mm, with a
    # thin handle on its +x side: a loop of bars 8 mm thick and 15 mm wide whose opening,
    # 4.5 cm deep and 5 cm tall, takes a finger.
    return ([cylinder("bottom", "z", (0.0, 0.0), 0.075, 0.0, 0.008)] +
            ring("wall", (0.0, 0.0), 0.070, 0.075, 0.0, 0.09, 24) +
            [box("handle_top", (0.072, 0.128), (-0.0075, 0.0075), (0.078, 0.086)),
             box("handle_bottom", (0.072, 0.128), (-0.0075, 0.0075), (0.020, 0.028)),
             box("handle_grip", (0.120, 0.128), (-0.0075, 0.0075), (0.020, 0.086))])


def pitcher():
    # A slim fridge-door water pitcher with a lid: the body 0.16 m along x, 0.066 m across y
    # (narrow enough for the open hand to straddle it from above) and 0.25 m tall, 2.6 l; on
    # its -x end a handle loop of a 2 x 2.6 cm grip bar and two arms, enclosing an opening
    # 6 cm deep (x) and 11 cm tall that takes a finger.
    return [box("body", (-0.08, 0.08), (-0.033, 0.033), (0.0, 0.25)),
            box("handle_top", (-0.16, -0.075), (-0.013, 0.013), (0.20, 0.22)),
            box("handle_bottom", (-0.16, -0.075), (-0.013, 0.013), (0.07, 0.09)),
            box("handle_grip", (-0.16, -0.14), (-0.013, 0.013), (0.07, 0.22))]


def cooler():
    # A small picnic cooler: the body 0.32 m along x, 0.22 m across y, 0.26 m tall, with its
    # swing handle raised: two posts at x = +/-0.12 and a grip bar 2.2 cm thick along x
    # 0.13 m above the lid.
    return [box("body", (-0.16, 0.16), (-0.11, 0.11), (0.0, 0.26)),
            box("post_minus", (-0.1275, -0.1125), (-0.0125, 0.0125), (0.255, 0.40)),
            box("post_plus", (0.1125, 0.1275), (-0.0125, 0.0125), (0.255, 0.40)),
            cylinder("grip", "x", (0.0, 0.39), 0.011, -0.1275, 0.1275)]


def bottle():
    # A 0.75 l glass wine bottle: body 0.074 m across and 0.19 m tall, a conical shoulder to
    # 0.23 m and a neck 0.03 m across up to 0.32 m.
    return [cylinder("body", "z", (0.0, 0.0), 0.037, 0.0, 0.19),
            frustum("shoulder", (0.0, 0.0), 0.037, 0.015, 0.19, 0.23),
            cylinder("neck", "z", (0.0, 0.0), 0.015, 0.23, 0.32)]


def soap_bottle():
    # A flat liquid-soap bottle: an oval 0.045 m across x (its narrow side) and 0.09 m along
    # y, 0.19 m tall, with a pump on top whose nozzle points +y.
    return [prism("body", ellipse((0.0, 0.0), 0.0225, 0.045), 0.0, 0.19),
            cylinder("pump", "z", (0.0, 0.0), 0.012, 0.185, 0.225),
            box("nozzle", (-0.005, 0.005), (0.0, 0.035), (0.213, 0.225))]


OBJECTS = {"can": can, "box": long_box, "power_drill": power_drill, "tea_box": tea_box,
           "cup": cup, "giant_teacup": giant_teacup, "pitcher": pitcher, "cooler": cooler,
           "bottle": bottle, "soap_bottle": soap_bottle}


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
