#!/usr/bin/env python3
"""Which probe conditioning lifts contacts off the Coulomb limit, and what it does to G0 (the
table of docs/modelling.md, "Contacts at the Coulomb limit").

usage: bench/probe_conditioning.py OUT [--study studies/friction-limit.toml]
       [--variant NAME:KEY=VALUE;KEY=VALUE ...] [--threads 2]

Runs the study into OUT/reference, then each variant into OUT/NAME: a copy of the reference's
prepared specimens (the same packings) probed and solved again with the variant's [probe] keys,
e.g. unload-reload:unload_reload=0.01 or rest-friction:rest_friction=0.4. The reference's probe
levels give the "gamma 1e-7" row (its gamma list must hold 1e-7). Finished folders are skipped,
so a killed run resumes. Per variant, density and aspect ratio the table gives the means over
the seeds, with the seed standard deviation, of: e0 and CN-particle of the state the probe
starts from (the prepared one where probe.json does not record it), the share of contacts
within 1 % of the limit there, the sliding share at the probe's end, the probe's G0 and the
elastic G0; and per variant and density the coefficient of variation of the probe's G0 over
the seeds (its scatter at a given CN, since the seeds of a condition share their CN to ~1 %),
and the linear fit of G0/p0^(1/3) against CN-particle over all its specimens. The table goes to
OUT/conditioning.md and stdout.
"""
import argparse
import json
import math
import pathlib
import re
import shutil
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent.parent
PREPARED = ("specimen", "input.json", "summary.json", "history.csv", "analysis.json")
DEFAULT_VARIANTS = ("unload-reload:unload_reload=0.01", "rest-friction:rest_friction=0.4")


def parse_variant(text):
    name, _, keys = text.partition(":")
    pairs = [k.split("=", 1) for k in keys.split(";") if k]
    if not name or not pairs or any(len(p) != 2 for p in pairs):
        sys.exit(f"bad --variant {text!r}: NAME:KEY=VALUE;KEY=VALUE")
    return name, pairs


def with_probe_keys(study_text, pairs):
    """The study text with the keys added to its [probe] table."""
    lines = "".join(f"{k} = {v}\n" for k, v in pairs)
    text, found = re.subn(r"^\[probe\]\n", "[probe]\n" + lines, study_text, count=1, flags=re.M)
    if not found:
        text = study_text + "\n[probe]\n" + lines
    return text


def run_study(binary, study, out, threads):
    command = [str(binary), "--threads", str(threads), "study", str(study), "-o", str(out)]
    print("+", " ".join(command), flush=True)
    code = subprocess.call(command)
    if code not in (0, 3):  # 3: some specimens failed; the table says which
        sys.exit(f"{' '.join(command)} exited with {code}")


def rows_of(out):
    return json.loads((out / "results.json").read_text())["rows"]


def mean_std(values):
    values = [v for v in values if v is not None and math.isfinite(v)]
    if not values:
        return None, None
    mean = sum(values) / len(values)
    if len(values) < 2:
        return mean, None
    return mean, math.sqrt(sum((v - mean) ** 2 for v in values) / (len(values) - 1))


def cell(values, spec, scale=1.0):
    mean, std = mean_std([None if v is None else v * scale for v in values])
    if mean is None:
        return "—"
    return format(mean, spec) + ("" if std is None else " ± " + format(std, spec))


def level_g0(folder, gamma):
    probe = json.loads((folder / "probe.json").read_text())
    for level in probe.get("levels", []):
        if abs(level["gamma"] / gamma - 1) < 0.05:
            return level["G0_MPa"]
    return None


def sliding_by(folder, gamma):
    """The sliding share at the first probe.csv row at or beyond gamma."""
    lines = (folder / "probe.csv").read_text().splitlines()
    header = lines[0].split(",")
    g, s = header.index("gamma"), header.index("sliding_fraction")
    first = float(lines[1].split(",")[g])
    for line in lines[1:]:
        fields = line.split(",")
        if float(fields[g]) - first >= gamma * (1 - 1e-9):
            return float(fields[s])
    return None


def at_start(row, key):
    """The held state's value where the probe recorded it (a conditioning changes the packing),
    else the prepared one."""
    value = row.get(key + "_start")
    return row.get(key) if value is None else value


def table_rows(name, out, gamma=None):
    """(variant, density, AR, per-seed dicts) of one study folder."""
    by_condition = {}
    for r in rows_of(out):
        key = (r["density"], r["aspect_ratio"])
        seed = by_condition.setdefault(key, {}).setdefault(r["seed"], {"row": r})
        seed[r["measurement"]] = r.get("G0_MPa")
        folder = out / "specimens" / r["specimen"]
        if r["measurement"] == "probe" and (folder / "probe.json").exists():
            seed["probe"] = level_g0(folder, gamma) if gamma else r.get("G0_MPa")
            seed["sliding"] = sliding_by(folder, gamma or 1e-6)
    return [(name, d, ar, list(seeds.values())) for (d, ar), seeds in sorted(by_condition.items())]


def linear_fit(points):
    n = len(points)
    if n < 3:
        return None
    mx = sum(x for x, _ in points) / n
    my = sum(y for _, y in points) / n
    sxx = sum((x - mx) ** 2 for x, _ in points)
    slope = sum((x - mx) * (y - my) for x, y in points) / sxx
    intercept = my - slope * mx
    ss_res = sum((y - slope * x - intercept) ** 2 for x, y in points)
    ss_tot = sum((y - my) ** 2 for _, y in points)
    return slope, intercept, 1 - ss_res / ss_tot


def markdown(conditions):
    header = ("| variant | density | AR | e0 | CN-particle | within 1 % of the limit "
              "| sliding by the end | G0 probe (MPa) | G0 elastic (MPa) |\n"
              "|---|---|---|---|---|---|---|---|---|")
    lines = [header]
    for name, density, ar, seeds in conditions:
        lines.append("| " + " | ".join([
            name, density, f"{ar:g}",
            cell([at_start(s["row"], "e0") for s in seeds], ".4f"),
            cell([at_start(s["row"], "cn_particle") for s in seeds], ".3f"),
            cell([s["row"].get("near_limit_1pct") for s in seeds], ".1f", 100) + " %",
            cell([s.get("sliding") for s in seeds], ".1f", 100) + " %",
            cell([s.get("probe") for s in seeds], ".1f"),
            cell([s.get("elastic") for s in seeds], ".1f")]) + " |")
    lines += ["", "| variant | density | seed CV of probe G0 (mean over AR) | seed CV of elastic G0 "
              "| G0/p0^(1/3) = a CN + b, probe: a, b, R² | elastic: a, b, R² |",
              "|---|---|---|---|---|---|"]
    variants = []
    for c in conditions:
        if c[0] not in variants:
            variants.append(c[0])
    for name in variants:
        fits = []
        for key in ("probe", "elastic"):
            points = [(at_start(s["row"], "cn_particle"), s[key] / s["row"]["p0_kPa"] ** (1 / 3))
                      for c in conditions if c[0] == name for s in c[3]
                      if s.get(key) and at_start(s["row"], "cn_particle")]
            fit = linear_fit(points)
            fits.append("—" if fit is None else f"{fit[0]:.2f}, {fit[1]:.1f}, {fit[2]:.3f}")
        for density in ("dense", "loose"):
            cvs = {}
            for key in ("probe", "elastic"):
                per_ar = []
                for c in conditions:
                    if c[0] == name and c[1] == density:
                        mean, std = mean_std([s.get(key) for s in c[3]])
                        if mean and std is not None:
                            per_ar.append(std / mean)
                cvs[key] = "—" if not per_ar else f"{100 * sum(per_ar) / len(per_ar):.1f} %"
            lines.append(f"| {name} | {density} | {cvs['probe']} | {cvs['elastic']} | "
                         f"{fits[0]} | {fits[1]} |")
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", type=pathlib.Path)
    parser.add_argument("--study", type=pathlib.Path, default=HERE / "studies/friction-limit.toml")
    parser.add_argument("--variant", action="append", default=None)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--binary", type=pathlib.Path, default=HERE / "build/g0lab")
    args = parser.parse_args()
    variants = [parse_variant(v) for v in (args.variant or DEFAULT_VARIANTS)]
    reference = args.out / "reference"
    run_study(args.binary, args.study, reference, args.threads)
    conditions = table_rows("reference", reference)
    conditions += table_rows("gamma 1e-7", reference, gamma=1e-7)
    base = args.study.read_text()
    for name, pairs in variants:
        out = args.out / name
        for folder in (reference / "specimens").iterdir():
            target = out / "specimens" / folder.name
            if not (target / "specimen").exists():
                target.mkdir(parents=True, exist_ok=True)
                for file in PREPARED[1:] + PREPARED[:1]:  # the specimen last: it marks done
                    shutil.copy2(folder / file, target / file)
        study = out / "study.toml"
        study.write_text(with_probe_keys(base, pairs))
        run_study(args.binary, study, out, args.threads)
        conditions += table_rows(name, out)
    text = markdown(conditions)
    (args.out / "conditioning.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
