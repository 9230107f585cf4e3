#!/usr/bin/env python3
"""Writes a sphere as a commercial CAD system's IGES export often holds a body: one untrimmed
rational B-spline surface (entity 128) with a pole at each end, a seam, no solid, no groups,
in inches. The tool cases remesh walls on it: the poles are degenerate edges, and the unit
is neither the mesh's (metres) nor OpenCASCADE's (millimetres).
    python3 tests/iges_sphere.py OUT.igs RADIUS_IN_METRES [CENTRE_X CENTRE_Y CENTRE_Z]
"""
import math
import sys


def sphere_parameters(radius, centre):
    """Entity 128's parameters: a full circle in u (9 points) swept along a half circle in v
    (5 points, pole to pole), degree 2 both ways, exact through its weights."""
    w = math.sqrt(0.5)
    circle = [(1, 0, 1), (1, 1, w), (0, 1, 1), (-1, 1, w), (-1, 0, 1), (-1, -1, w), (0, -1, 1), (1, -1, w), (1, 0, 1)]
    profile = [(0, -1, 1), (1, -1, w), (1, 0, 1), (1, 1, w), (0, 1, 1)]  # (r, z, weight)
    u_knots = [0, 0, 0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1, 1, 1]
    v_knots = [0, 0, 0, 0.5, 0.5, 1, 1, 1]
    weights, points = [], []
    for r, z, wv in profile:
        for cx, cy, wu in circle:
            weights.append(wu * wv)
            points += [centre[0] + radius * cx * r, centre[1] + radius * cy * r, centre[2] + radius * z]
    # K1, K2, M1, M2, closed in u, not in v, rational, not periodic.
    reals = u_knots + v_knots + weights + points + [0, 1, 0, 1]
    return [128, 8, 4, 2, 2, 1, 0, 0, 0, 0] + [float(x) for x in reals]


def field(value):
    if isinstance(value, int):
        return str(value)
    return repr(float(value)).replace("e", "D")


def hollerith(text):
    return f"{len(text)}H{text}"


def section(fields, letter, width=72):
    """Joins a section's fields into records of `width` columns, breaking after a delimiter."""
    lines, line = [], ""
    for i, value in enumerate(fields):
        piece = value + (";" if i == len(fields) - 1 else ",")
        if len(line) + len(piece) > width:
            lines.append(line)
            line = ""
        line += piece
    if line:
        lines.append(line)
    return [f"{l:<{width}}{letter}{i + 1:7d}" for i, l in enumerate(lines)]


def main():
    out, radius_m = sys.argv[1], float(sys.argv[2])
    centre_m = [float(c) for c in sys.argv[3:6]] if len(sys.argv) >= 6 else [0.0, 0.0, 0.0]
    inch = 0.0254
    params = sphere_parameters(radius_m / inch, [c / inch for c in centre_m])
    start = [f"{'a sphere as one rational B-spline surface, in inches':<72}S{1:7d}"]
    global_fields = [hollerith(","), hollerith(";"), hollerith("sphere"), hollerith(out.split("/")[-1]),
                     hollerith("remesh tests"), hollerith("1"), "32", "38", "6", "308", "15", hollerith("sphere"),
                     "1.0", "1", hollerith("INCH"), "1", "0.0", hollerith("20261221.120000"), "1.0D-8", "0.0",
                     hollerith("remesh"), hollerith("remesh"), "11", "0"]
    glob = section(global_fields, "G")
    # Parameter data: 64 columns, then the pointer to the entity's directory entry.
    data_lines = [l[:64] for l in section([field(p) for p in params], "P", 64)]
    data = [f"{l:<64} {1:7d}P{i + 1:7d}" for i, l in enumerate(data_lines)]
    directory = [
        f"{128:8d}{1:8d}{0:8d}{0:8d}{0:8d}{0:8d}{0:8d}{0:8d}{'00000000':>8}D{1:7d}",
        f"{128:8d}{0:8d}{0:8d}{len(data):8d}{0:8d}{'':8}{'':8}{'SPHERE':>8}{0:8d}D{2:7d}",
    ]
    terminate = f"S{len(start):7d}G{len(glob):7d}D{len(directory):7d}P{len(data):7d}"
    terminate = f"{terminate:<72}T{1:7d}"
    with open(out, "w") as f:
        f.write("\n".join(start + glob + directory + data + [terminate]) + "\n")


if __name__ == "__main__":
    main()
