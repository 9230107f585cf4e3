"""Reads the pieces the tools write (raw appended binary, UInt64 headers) without VTK or any
code of the project, so tests can check meshes independently.

    piece = read_piece("mesh_0.vtu"); piece["Points"], piece["connectivity"], piece["Patch"]
"""
import os
import re
import struct

TYPES = {"Float64": ("d", 8), "Float32": ("f", 4), "Int64": ("q", 8), "Int32": ("i", 4),
         "UInt8": ("B", 1), "UInt64": ("Q", 8), "Int8": ("b", 1), "UInt32": ("I", 4)}


def arrays(data):
    """The appended arrays of a piece: (name, type, components, start of values, count)."""
    head_end = data.find(b"<AppendedData")
    start = data.find(b"_", head_end) + 1
    out = []
    for m in re.finditer(rb"<(?:DataArray|Array)([^>]*)>", data[:head_end]):
        attrs = dict(re.findall(rb'(\w+)="([^"]*)"', m.group(1)))
        kind = attrs.get(b"type", b"").decode()
        if kind not in TYPES or b"offset" not in attrs:
            continue
        at = start + int(attrs[b"offset"])
        size = struct.unpack_from("<Q", data, at)[0]
        width = TYPES[kind][1]
        out.append((attrs.get(b"Name", b"Points").decode(), kind, int(attrs.get(b"NumberOfComponents", b"1")),
                    at + 8, size // width))
    return out


def read_piece(path):
    """Every numeric appended array of a piece by name, as lists of tuples of its components."""
    with open(path, "rb") as f:
        data = f.read()
    out = {}
    for name, kind, components, start, count in arrays(data):
        values = struct.unpack_from(f"<{count}{TYPES[kind][0]}", data, start)
        out[name] = [values[i:i + components] for i in range(0, count, components)] if components > 1 else list(values)
    return out


def pieces(pvtu):
    """The piece files a .pvtu names, as paths beside it."""
    with open(pvtu) as f:
        sources = re.findall(r'Source="([^"]*)"', f.read())
    return [os.path.join(os.path.dirname(pvtu), s) for s in sources]


def wall_triangles(pvtu, patch):
    """The triangles of one patch in every piece: (owned, [(global id, point)] * 3) each."""
    out = []
    for path in pieces(pvtu):
        p = read_piece(path)
        starts = [0] + p["offsets"][:-1]
        for cell, (start, kind) in enumerate(zip(starts, p["types"])):
            if kind == 5 and p["Patch"][cell] == patch:
                corners = [(p["GlobalPointIds"][n], p["Points"][n]) for n in p["connectivity"][start:start + 3]]
                out.append((p["vtkGhostType"][cell] == 0, corners))
    return out

