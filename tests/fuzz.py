#!/usr/bin/env python3
"""Hostile input for the reading tools: a seeded generator damages the demo's pieces (or its
serial .msh, .cgns and .vtu, for remesh-split) and runs a tool on each damaged input, asserting the
contract of the README's exit-status paragraph: exit 0 (the damage was harmless), or exit 1
with exactly one line on stderr, from rank 0,
naming a file and the problem; never a crash, a hang or MPI's abort noise; no output left
after a failure; the input untouched either way.

    tests/fuzz.py --tools DIR --data DIR [--seed S] [--count N] [--ranks 2]

The corpus is made here each run (nothing damaged is kept); a failing case prints its seed
and case number, which reproduce it.
"""
import argparse
import hashlib
import os
import random
import re
import shutil
import struct
import subprocess
import sys
import tempfile

from vtu import TYPES, arrays

def digest(folder):
    h = hashlib.sha256()
    for name in sorted(os.listdir(folder)):
        h.update(name.encode())
        with open(os.path.join(folder, name), "rb") as f:
            h.update(f.read())
    return h.hexdigest()


def damage(rng, folder, pvtu):
    """Damages one copy of the mesh in `folder` in place; returns what was done."""
    pieces = sorted(f for f in os.listdir(folder) if f.endswith(".vtu"))
    victim = os.path.join(folder, rng.choice(pieces))
    kind = rng.choice(["piece"] * 7 + ["drop-piece", "duplicate-piece"])
    if kind == "drop-piece":
        os.remove(victim)
        return f"{kind} {os.path.basename(victim)}"
    if kind == "duplicate-piece":
        text = open(pvtu).read()
        sources = re.findall(r'<Piece Source="([^"]*)"/>', text)
        text = text.replace(f'<Piece Source="{sources[-1]}"/>', f'<Piece Source="{sources[0]}"/>')
        open(pvtu, "w").write(text)
        return f"{kind} {sources[0]}"
    return damage_piece(rng, victim)


def damage_piece(rng, victim):
    """Damages one .vtu as the tools write it (raw appended) in place; returns what was done."""
    data = bytearray(open(victim, "rb").read())
    head_end = data.find(b"<AppendedData")
    kind = rng.choice(["truncate", "header-byte", "data-byte", "attribute", "value", "value", "value"])
    what = f"{kind} {os.path.basename(victim)}"
    if kind == "truncate":
        data = data[: rng.randrange(len(data))]
    elif kind == "header-byte":
        for _ in range(rng.randint(1, 4)):
            data[rng.randrange(head_end)] = rng.randrange(256)
    elif kind == "data-byte":
        for _ in range(rng.randint(1, 16)):
            data[rng.randrange(head_end, len(data))] = rng.randrange(256)
    elif kind == "attribute":
        # Swap the values of two attributes of the same name (types, names, component counts,
        # offsets, the byte order or header type claimed).
        name = rng.choice([b"type", b"Name", b"NumberOfComponents", b"offset", b"NumberOfPoints",
                           b"NumberOfCells", b"header_type", b"byte_order"])
        spans = [m.span(1) for m in re.finditer(rb" " + name + rb'="([^"]*)"', bytes(data[:head_end]))]
        if name == b"header_type":
            data[:head_end] = data[:head_end].replace(b'header_type="UInt64"', b'header_type="UInt32"')
        elif name == b"byte_order":
            data[:head_end] = data[:head_end].replace(b'"LittleEndian"', b'"BigEndian"   ')
        elif len(spans) >= 2:
            a, b = sorted(rng.sample(spans, 2))
            va, vb = bytes(data[a[0]:a[1]]), bytes(data[b[0]:b[1]])
            data[b[0]:b[1]] = va
            data[a[0]:a[1]] = vb
        what += f" {name.decode()}"
    elif kind == "value":
        name, vtype, comps, start, count = rng.choice(arrays(bytes(data)))
        if count > 0:
            code, width = TYPES[vtype]
            index = rng.randrange(count)
            if vtype.startswith("Float"):
                value = rng.choice([float("nan"), float("inf"), -float("inf"), 1e300, -1e300, 0.0, -1.0])
            else:
                bits = 8 * width
                low, high = (-(1 << (bits - 1)), (1 << (bits - 1)) - 1) if code.islower() else (0, (1 << bits) - 1)
                value = rng.choice([low, high, -1 if code.islower() else high, 0, 7, 1 << (bits - 2)])
            struct.pack_into("<" + code, data, start + index * width, value)
            what += f" {name}[{index}]={value}"
    open(victim, "wb").write(data)
    return what


def damage_msh(rng, path):
    """Damages a serial .msh in place (ASCII or binary); returns what was done."""
    data = bytearray(open(path, "rb").read())
    binary = b"\n4.1 1 8" in data[:40]
    kind = rng.choice(["truncate", "byte", "byte"] + ([] if binary else ["count", "node-ref", "repeat-line"]))
    what = f"{kind} {os.path.basename(path)}"
    body = data.find(b"$Nodes")
    if kind == "truncate":
        data = data[: rng.randrange(len(data))]
    elif kind == "byte":
        for _ in range(rng.randint(1, 8)):
            data[rng.randrange(body, len(data))] = rng.choice(b"0123456789 -.e\n$" + bytes([rng.randrange(256)]))
    elif kind == "count":
        section = rng.choice([b"$Nodes\n", b"$Elements\n"])
        start = data.find(section) + len(section)
        end = data.find(b"\n", start)
        value = int(data[start:end])
        data[start:end] = str(rng.choice([0, value - 1, value + 1, value * 1000, -value])).encode()
        what += f" {section.strip().decode()}"
    elif kind == "node-ref":
        start = data.find(b"\n", data.find(b"$Elements\n") + 11) + 1
        lines = data[start:].split(b"\n")
        k = rng.randrange(len(lines) // 2)
        words = lines[k].split()
        if len(words) > 4:
            words[-1] = rng.choice([b"0", b"-3", b"99999999", words[-2]])
            lines[k] = b" ".join(words)
        data[start:] = b"\n".join(lines)
    elif kind == "repeat-line":
        start = data.find(b"\n", data.find(b"$Nodes\n") + 7) + 1
        end = data.find(b"\n", start) + 1
        at = data.find(b"\n", start + rng.randrange(1000, 100000)) + 1
        data[at:at] = data[start:end]
    open(path, "wb").write(data)
    return what


def damage_bytes(rng, path):
    """Damages a file in place (a CGNS file, a zlib-compressed .vtu): cut short or bytes overwritten."""
    data = bytearray(open(path, "rb").read())
    kind = rng.choice(["truncate", "byte", "byte"])
    if kind == "truncate":
        data = data[: rng.randrange(len(data))]
    else:
        for _ in range(rng.randint(1, 8)):
            data[rng.randrange(len(data))] = rng.randrange(256)
    open(path, "wb").write(data)
    return f"{kind} {os.path.basename(path)}"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tools", required=True)
    ap.add_argument("--data", required=True)
    ap.add_argument("--seed", type=int, default=12)
    ap.add_argument("--count", type=int, default=200)
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--mpiexec", default="mpiexec.mpich")
    args = ap.parse_args()
    args.tools, args.data = os.path.abspath(args.tools), os.path.abspath(args.data)
    work = tempfile.mkdtemp(prefix="remesh-fuzz.")
    n = str(args.ranks)

    def tool(name, *rest, cwd=None, timeout=120):
        return subprocess.run([args.mpiexec, "-n", n, os.path.join(args.tools, name), *rest], cwd=cwd,
                              capture_output=True, text=True, errors="replace", timeout=timeout)

    try:
        # The clean corpus: the demo split, marked and coloured, each a .pvtu with its pieces.
        clean = os.path.join(work, "clean")
        os.makedirs(clean)
        for step in (["remesh-split", "-i", os.path.join(args.data, "store.msh"), "-o", "store.pvtu"],
                     ["remesh-mark", "-i", "store.pvtu", "-o", "marked.pvtu", "--max-sliver", "3.5", "--no-size"],
                     ["remesh-colour", "-i", "marked.pvtu", "-o", "coloured.pvtu"]):
            r = tool(*step, cwd=clean)
            if r.returncode != 0:
                sys.exit(f"fuzz: setting up failed: {' '.join(step)}: {r.stderr.strip()}")
        # Serial meshes for remesh-split's import: the demo's own (msh 2.2 ASCII) and Gmsh's 4.1
        # binary rewrite of it.
        shutil.copy(os.path.join(args.data, "store.msh"), os.path.join(clean, "serial.msh"))
        r = subprocess.run(["gmsh", os.path.join(clean, "serial.msh"), "-0", "-format", "msh41", "-bin", "-o",
                            os.path.join(clean, "serial-bin.msh")], capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"fuzz: setting up failed: gmsh: {r.stderr.strip()}")
        r = tool("remesh-export", "-i", "store.pvtu", "-o", "serial.cgns", cwd=clean)
        if r.returncode != 0:
            sys.exit(f"fuzz: setting up failed: remesh-export: {r.stderr.strip()}")
        # Serial .vtu files: a one-rank split's piece (raw appended) and VTK's own writer's
        # rewrite of it with its defaults (appended base64, zlib), from the system python.
        one = subprocess.run([args.mpiexec, "-n", "1", os.path.join(args.tools, "remesh-split"), "-i", "store.pvtu",
                              "-o", "one.pvtu"], cwd=clean, capture_output=True, text=True)
        if one.returncode != 0:
            sys.exit(f"fuzz: setting up failed: remesh-split: {one.stderr.strip()}")
        os.rename(os.path.join(clean, "one_0.vtu"), os.path.join(clean, "serial.vtu"))
        os.remove(os.path.join(clean, "one.pvtu"))
        r = subprocess.run([os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts", "vtk-rewrite"),
                            os.path.join(clean, "serial.vtu"), os.path.join(clean, "serial-vtk.vtu")],
                           capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"fuzz: setting up failed: VTK's writer: {r.stderr.strip()}")
        # What reads what: every tool that reads a mesh, on the stage output it expects.
        runs = [("remesh-check", "store", []), ("remesh-split", "store", ["-o", "out.pvtu"]),
                ("remesh-mark", "store", ["-o", "out.pvtu"]), ("remesh-move", "store",
                 ["-o", "out.pvtu", "--patch", "3", "--translate", "0", "0", "-0.01"]),
                ("remesh-colour", "marked", ["-o", "out.pvtu"]), ("remesh-repartition", "coloured", ["-o", "out.pvtu"]),
                ("remesh-balance", "store", ["-o", "out.pvtu", "--threshold", "1.0"]),
                ("remesh-cycle", "marked", ["-o", "out.pvtu"]),
                ("remesh-split", "serial.msh", ["-o", "out.pvtu"]), ("remesh-split", "serial-bin.msh", ["-o", "out.pvtu"]),
                ("remesh-split", "serial.cgns", ["-o", "out.pvtu"]), ("remesh-split", "serial.vtu", ["-o", "out.pvtu"]),
                ("remesh-split", "serial-vtk.vtu", ["-o", "out.pvtu"])]
        rng = random.Random(args.seed)
        failures, outcomes = [], {0: 0, 1: 0}
        for case in range(args.count):
            name, stem, extra = rng.choice(runs)
            folder = os.path.join(work, f"case{case}")
            os.makedirs(folder)
            if "." in stem:
                shutil.copy(os.path.join(clean, stem), folder)
                damage_serial = {"serial.msh": damage_msh, "serial-bin.msh": damage_msh, "serial.vtu": damage_piece,
                                 "serial-vtk.vtu": damage_bytes, "serial.cgns": damage_bytes}[stem]
                what, source = damage_serial(rng, os.path.join(folder, stem)), stem
            else:
                for f in os.listdir(clean):
                    if f.startswith(stem + ".") or f.startswith(stem + "_"):
                        shutil.copy(os.path.join(clean, f), folder)
                what, source = damage(rng, folder, os.path.join(folder, stem + ".pvtu")), stem + ".pvtu"
            before = digest(folder)
            label = f"seed {args.seed} case {case}: {name} on {what}"
            try:
                r = tool(name, "-i", source, *extra, cwd=folder)
            except subprocess.TimeoutExpired:
                failures.append(f"{label}: hung")
                continue
            lines = [line for line in r.stderr.splitlines() if line.strip()]
            after_files = set(os.listdir(folder))
            wrote = "out.pvtu" in after_files
            if r.returncode == 1:
                outcomes[1] += 1
                problem = None
                if len(lines) != 1:
                    problem = f"{len(lines)} lines on stderr: {lines[:4]}"
                elif not lines[0].startswith(name + ": error: ") or "(rank" in lines[0]:
                    problem = f"not a tool's one-line error: {lines[0]}"
                elif not re.search(r"\.(pvtu|vtu|msh|cgns)\b", lines[0]):
                    problem = f"the error names no file: {lines[0]}"
                elif wrote or any(f.startswith(".") or f.startswith("out_") for f in after_files):
                    problem = f"output left after a failure: {sorted(after_files)}"
                if problem:
                    failures.append(f"{label}: {problem}")
            elif r.returncode == 0:
                outcomes[0] += 1
                if extra and not wrote:
                    failures.append(f"{label}: exit 0 without an output")
            else:
                failures.append(f"{label}: exit status {r.returncode}: {lines[-3:]}")
            if os.path.exists(os.path.join(folder, "out.pvtu")):
                for f in os.listdir(folder):
                    if f.startswith("out"):
                        os.remove(os.path.join(folder, f))
            if digest(folder) != before:
                failures.append(f"{label}: the input was changed")
            shutil.rmtree(folder, ignore_errors=True)
        for f in failures:
            print("FAIL", f)
        print(f"fuzz: {args.count} damaged inputs (seed {args.seed}): {outcomes[1]} refused with one line, "
              f"{outcomes[0]} accepted as harmless, {len(failures)} broke the contract")
        print(f"{args.count - len(failures)} passed, {len(failures)} failed")
        return 1 if failures else 0
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
