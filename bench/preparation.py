#!/usr/bin/env python3
"""Whole-run benchmark of one preparation: prepares a specimen (default: dense, 4000 clumps,
AR 1.5, 500 kPa, 2 threads) into a temporary folder and prints one JSON line with the method,
the steps and seconds of the whole run and of each stage, and the specimen's e0 and CNs.
Steps do not depend on the machine's speed; quote them beside every time.

usage: bench/preparation.py [--method fire|servo] [--density dense|loose] [--particles 4000]
       [--aspect-ratio 1.5] [--seed 1] [--threads 2] [--g0lab build/g0lab]
"""
import argparse
import json
import pathlib
import subprocess
import tempfile

HERE = pathlib.Path(__file__).resolve().parent.parent


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--method", default="fire", choices=["fire", "servo"])
    p.add_argument("--density", default="dense", choices=["dense", "loose"])
    p.add_argument("--particles", type=int, default=4000)
    p.add_argument("--aspect-ratio", type=float, default=1.5)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--g0lab", default=str(HERE / "build" / "g0lab"))
    a = p.parse_args()
    friction = 0.0 if a.density == "dense" else 0.5
    with tempfile.TemporaryDirectory(prefix="g0lab-bench-") as tmp:
        tmp = pathlib.Path(tmp)
        spec = tmp / "specimen.toml"
        spec.write_text(f"[specimen]\nparticles = {a.particles}\naspect_ratio = {a.aspect_ratio}\n"
                        f"seed = {a.seed}\n[preparation]\nmethod = \"{a.method}\"\n"
                        f"friction = {friction}\nconfining_pressure_kPa = 500\n")
        subprocess.run([a.g0lab, "--threads", str(a.threads), "prepare", spec, "-o", tmp / "out"],
                       check=True, stdout=subprocess.DEVNULL)
        s = json.loads((tmp / "out" / "summary.json").read_text())
    print(json.dumps({
        "case": f"prepare-{a.density}-{a.particles}-ar{a.aspect_ratio}-seed{a.seed}",
        "method": a.method, "threads": a.threads, "steps": s["steps"],
        "seconds": round(s["wall_time_s"], 1),
        "stages": {st["name"]: {"steps": st["steps"], "seconds": round(st["wall_time_s"], 1),
                                "method": st["method"]} for st in s["stages"]},
        "e0": round(s["e0"], 4), "cn_particle": s["cn_particle"], "cn_sphere": s["cn_sphere"]}))


if __name__ == "__main__":
    main()
