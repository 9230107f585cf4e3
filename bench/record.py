"""A benchmark's figures as bench/results/NAME.json: what was run, on what, and its tables.

Each table is a title, column names and rows; notes are sentences that go under the tables.
The commit is the clone's (marked modified if its code is), or $REMESH_BENCH_COMMIT: the commit
a frozen copy of the tools ($REMESH_BIN) was built from.
bench/report renders every result into docs/benchmarks.md, so the figures there are the ones
the scripts measured, never pasted.
"""
import datetime
import json
import os
import platform
import subprocess


def machine():
    cores = os.cpu_count()
    memory = 0
    with open("/proc/meminfo") as f:
        for line in f:
            if line.startswith("MemTotal:"):
                memory = int(line.split()[1]) // (1024 * 1024)
    return f"{cores} cores, {memory} GB, {platform.system()} {platform.release()}"


def commit(root):
    try:
        head = subprocess.run(["git", "-C", root, "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                              check=True).stdout.strip()
        # The results and the report a run writes do not make the code it ran modified.
        dirty = subprocess.run(["git", "-C", root, "status", "--porcelain", "--untracked-files=no", "--", ".",
                                ":!bench/results", ":!docs/benchmarks.md"],
                               capture_output=True, text=True, check=True).stdout.strip()
        return head + (" (modified)" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


class Result:
    def __init__(self, title, about):
        self.title, self.about, self.tables, self.notes = title, about, [], []

    def table(self, title, columns, rows):
        self.tables.append({"title": title, "columns": list(columns), "rows": [list(r) for r in rows]})

    def note(self, text):
        self.notes.append(text)

    def save(self):
        root = os.environ["REMESH_ROOT"]
        name = os.environ["REMESH_BENCH_NAME"]
        out = {"benchmark": name, "title": self.title, "about": self.about,
               "command": os.environ["REMESH_BENCH_COMMAND"], "date": datetime.date.today().isoformat(),
               "commit": os.environ.get("REMESH_BENCH_COMMIT") or commit(root), "machine": machine(), "tables": self.tables, "notes": self.notes}
        folder = os.path.join(root, "bench", "results")
        os.makedirs(folder, exist_ok=True)
        path = os.path.join(folder, name + ".json")
        with open(path + ".tmp", "w") as f:
            json.dump(out, f, indent=1)
            f.write("\n")
        os.replace(path + ".tmp", path)
        print(f"{name}: figures in {os.path.relpath(path, root)}")
