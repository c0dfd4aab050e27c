#!/usr/bin/env python3
"""Reads the JSON lines of bench/compare.sh (from files or standard input) and prints, per case,
each code's steps/s by round, g0lab's ratio against each peer per round (1 thread) and their
medians, and the median 2-thread scaling: the figures docs/performance.md quotes.

usage: bench/compare.sh pour-spheres 3 | tee out.jsonl; bench/ratios.py out.jsonl
"""
import fileinput
import json
import statistics


def main():
    runs = {}  # case -> list of rounds, each {code: steps/s, "g0lab-2": ...}
    for line in fileinput.input():
        line = line.strip()
        if not line.startswith("{"):
            continue
        r = json.loads(line)
        case = r["case"]
        code = r["code"] if r["code"] == "g0lab" else r["code"].split()[0].split("-")[0]
        if code == "g0lab":  # a "binary" field tells builds apart (compared side by side)
            code = f"g0lab[{r['binary']}]" if "binary" in r else "g0lab"
            key = f"{code}-{r['threads']}"
        else:
            key = code
        rounds = runs.setdefault(case, [{}])
        if key in rounds[-1]:
            rounds.append({})
        rounds[-1][key] = r["steps_per_s"]
    for case, rounds in runs.items():
        print(f"{case}: {len(rounds)} rounds")
        codes = sorted({k for r in rounds for k in r})
        for code in codes:
            print(f"  {code:10s}", ", ".join(str(r.get(code, "-")) for r in rounds))
        builds = sorted({c[:-2] for c in codes if c.startswith("g0lab") and c.endswith("-1")})
        peers = [c for c in codes if not c.startswith("g0lab")]
        for build in builds:
            one, two = f"{build}-1", f"{build}-2"
            for peer in peers:
                ratios = [r[one] / r[peer] for r in rounds if peer in r and one in r]
                if ratios:
                    print(f"  {build}/{peer} (1 thread): " + ", ".join(f"{x:.2f}" for x in ratios)
                          + f"; median {statistics.median(ratios):.2f}x")
            scaling = [r[two] / r[one] for r in rounds if one in r and two in r]
            if scaling:
                print(f"  {build} 2-thread scaling: " + ", ".join(f"{x:.2f}" for x in scaling)
                      + f"; median {statistics.median(scaling):.2f}x")


if __name__ == "__main__":
    main()
