#!/usr/bin/env python3
"""Shares of a step by part, from a perf profile of g0lab (the table of docs/performance.md).

usage: perf record -g -o prof.data build/g0lab bench pour-spheres --settled F --timed-threads 1
       bench/profile_shares.py prof.data [more.data ...]

Each sampled function (self time, `perf report --no-children`) goes to one part of the step by
its name; what matches no part is listed as "other" with its largest functions.
"""
import re
import subprocess
import sys

PARTS = [  # (part, pattern on the symbol), first match wins
    ("pair law (contact::resolve, batched)", r"contact::resolve|add_scalar_pair"),
    ("pair pass: distance tests, staging, deferred replay", r"ContactForces::compute"),
    ("scatter of forces and torques", r"add_batch_forces"),
    ("wall forces", r"add_wall_forces"),
    ("integrator", r"advance_clump|rotate_|turn_tops|turn_general_body|spin_spheres|place_spheres|update_sphere_positions"),
    ("neighbour list: check and rebuilds",
     r"NeighborList|find_partners|CellGrid|carry_pair_history|build_wall_list|index_rows"),
    ("unbalanced-force and wall sums", r"unbalanced_ratio|ordered_sum|finish_step|blocked_sums"),
    ("blow-up check", r"check_state"),
    ("servo and stage bookkeeping", r"drive_walls|Stage|run_stage|servo|measure_state"),
    ("threads waiting (libgomp, sched_yield)", r"libgomp|GOMP|gomp_|sched_yield"),
    ("kernel", r"\[k\]"),
]


def shares(path):
    out = subprocess.run(["perf", "report", "-i", path, "--no-children", "--stdio",
                          "--sort", "dso,symbol", "-g", "none"],
                         capture_output=True, text=True, check=True).stdout
    rows = []
    for line in out.splitlines():
        m = re.match(r"\s*([0-9.]+)%\s+(\S+)\s+(\[.\])\s+(.*)", line)
        if m:
            pct, dso, kind, sym = float(m[1]), m[2], m[3], m[4].rstrip(" -")
            rows.append((pct, f"{dso} {kind} {sym}"))
    total = {}
    other = []
    for pct, name in rows:
        for part, pattern in PARTS:
            if re.search(pattern, name):
                total[part] = total.get(part, 0.0) + pct
                break
        else:
            other.append((pct, name))
    total["other"] = sum(p for p, _ in other)
    return total, sorted(other, reverse=True)[:3]


def main():
    results = [shares(p) for p in sys.argv[1:]]
    print("| part | " + " | ".join(sys.argv[1:]) + " |")
    print("|---|" + "---|" * len(results))
    for part in [p for p, _ in PARTS] + ["other"]:
        cells = [f"{r[0].get(part, 0.0):.1f} %" for r in results]
        if any(c != "0.0 %" for c in cells):
            print(f"| {part} | " + " | ".join(cells) + " |")
    for path, (_, top) in zip(sys.argv[1:], results):
        print(f"\n{path}: largest of other: " + "; ".join(f"{n} {p:.1f} %" for p, n in top))


if __name__ == "__main__":
    main()
