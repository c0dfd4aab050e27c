#!/usr/bin/env python3
"""Do two preparation methods give the same specimens? Prepares and probes every case (aspect
ratio x density x seed) with each method, then tabulates, per case and method, the means of e0,
CN-particle, CN-sphere and probe G0 over the seeds with their standard errors, and whether the
two methods' means differ by less than two standard errors of the difference.

usage: bench/preparation_equivalence.py OUT [--particles 1000] [--aspect-ratios 1.0,1.5,2.5]
       [--seeds 1,2,3] [--methods fire,servo] [--densities dense,loose] [--jobs 2]

A method is `fire`, `servo`, or a variant NAME:KEY=VALUE;KEY=VALUE whose NAME starts with one of
them, with more [preparation] keys, e.g. the servo's halving check:
  servo-half:servo_gain=0.05;max_strain_rate_per_s=2.5;approach_strain_rate_per_s=25
The first and the last method are compared.

Finished folders are skipped, so a killed run resumes. Each specimen runs on one thread, `--jobs`
at a time. The table goes to OUT/equivalence.md and stdout.
"""
import argparse
import concurrent.futures
import json
import math
import pathlib
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent.parent
FRICTION = {"dense": 0.0, "loose": 0.5}
QUANTITIES = [("e0", "e0", "{:.4f}"), ("cn_particle", "CN-particle", "{:.3f}"),
              ("cn_sphere", "CN-sphere", "{:.3f}"), ("G0_MPa", "G0 (MPa)", "{:.1f}")]


def run_case(g0lab, folder, particles, ar, density, seed, method):
    folder.mkdir(parents=True, exist_ok=True)
    name, _, extra = method.partition(":")
    keys = "".join(f"{kv}\n" for kv in extra.split(";") if kv)
    spec = folder / "specimen.toml"
    spec.write_text(f"[specimen]\nparticles = {particles}\naspect_ratio = {ar}\nseed = {seed}\n"
                    f"[preparation]\nmethod = \"{name.split('-')[0]}\"\n"
                    f"friction = {FRICTION[density]}\n{keys}")
    if not (folder / "specimen").exists():
        subprocess.run([g0lab, "--threads", "1", "prepare", spec, "-o", folder], check=True,
                       stdout=subprocess.DEVNULL)
    if not (folder / "probe.json").exists():
        subprocess.run([g0lab, "--threads", "1", "probe", folder, "--max-holds", "100"],
                       check=True, stdout=subprocess.DEVNULL)
    summary = json.loads((folder / "summary.json").read_text())
    probe = json.loads((folder / "probe.json").read_text())
    return {"e0": summary["e0"], "cn_particle": summary["cn_particle"],
            "cn_sphere": summary["cn_sphere"], "G0_MPa": probe["G0_MPa"],
            "steps": summary["steps"], "seconds": summary["wall_time_s"]}


def mean_se(values):
    n = len(values)
    mean = sum(values) / n
    if n < 2:
        return mean, float("nan")
    var = sum((v - mean) ** 2 for v in values) / (n - 1)
    return mean, math.sqrt(var / n)


def table(results, args):
    methods = args.methods
    lines = [f"{args.particles} clumps, 500 kPa, seeds {', '.join(map(str, args.seeds))}; mean "
             f"+- standard error over the seeds; 'agree' when the two methods' means differ by "
             f"less than 2 standard errors of the difference.", "",
             "| AR | density | quantity | " + " | ".join(m.split(":")[0] for m in methods) +
             " | difference | agree |",
             "|---|---|---|" + "---|" * len(methods) + "---|---|"]
    for ar in args.aspect_ratios:
        for density in args.densities:
            stats = {m: [results[(ar, density, s, m)] for s in args.seeds] for m in methods}
            for key, label, fmt in QUANTITIES + [("steps", "steps", "{:.0f}")]:
                cells, ms = [], []
                for m in methods:
                    mean, se = mean_se([r[key] for r in stats[m]])
                    ms.append((mean, se))
                    cells.append(f"{fmt.format(mean)} +- {fmt.format(se)}")
                (m1, s1), (m2, s2) = ms[0], ms[-1]
                diff = m1 - m2
                if key == "steps":
                    verdict = f"first / last {m1 / m2:.2f}" if m2 > 0 else ""
                else:
                    verdict = "yes" if abs(diff) <= 2 * math.hypot(s1, s2) else "**no**"
                lines.append(f"| {ar} | {density} | {label} | " + " | ".join(cells) +
                             f" | {fmt.format(diff)} | {verdict} |")
    return "\n".join(lines) + "\n"


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("out", type=pathlib.Path)
    p.add_argument("--g0lab", default=str(HERE / "build" / "g0lab"))
    p.add_argument("--particles", type=int, default=1000)
    p.add_argument("--aspect-ratios", default="1.0,1.5,2.5")
    p.add_argument("--seeds", default="1,2,3")
    p.add_argument("--methods", default="fire,servo")
    p.add_argument("--densities", default="dense,loose")
    p.add_argument("--jobs", type=int, default=2)
    args = p.parse_args()
    args.aspect_ratios = [float(a) for a in args.aspect_ratios.split(",")]
    args.seeds = [int(s) for s in args.seeds.split(",")]
    args.methods = args.methods.split(",")
    args.densities = args.densities.split(",")
    cases = [(ar, d, s, m) for ar in args.aspect_ratios for d in args.densities
             for s in args.seeds for m in args.methods]
    results = {}
    with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        futures = {pool.submit(run_case, args.g0lab,
                               args.out / f"ar{ar}-{d}-seed{s}-{m.split(':')[0]}",
                               args.particles, ar, d, s, m):
                   (ar, d, s, m) for ar, d, s, m in cases}
        for f in concurrent.futures.as_completed(futures):
            results[futures[f]] = f.result()
            print("done", futures[f], results[futures[f]], file=sys.stderr, flush=True)
    text = table(results, args)
    (args.out / "equivalence.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
