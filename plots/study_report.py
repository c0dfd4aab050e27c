#!/usr/bin/env python3
"""Report of a g0lab study: RESULTS_DIR/report.md and a self-contained RESULTS_DIR/report.html.

Usage: python3 plots/study_report.py RESULTS_DIR

Reads results.json and the figures that plots/study_figures.py wrote into RESULTS_DIR/figures.
report.md links the PNGs; report.html embeds them, so it opens offline with nothing beside it.
"""

import argparse
import base64
import html
import json
import math
import os
import sys
import tempfile

import empirical  # beside this script

FIGURE_CAPTIONS = (
    ("g0_vs_p0", "G0 versus confining pressure p0 (AR 1.5, dense and loose), power-law fits"),
    ("g0_vs_e0", "G0 versus void ratio e0 (AR 1.5, preparation friction 0.0 to 0.525)"),
    ("g0_vs_deposition_angle",
     "G0 versus deposition angle (dense and loose), random orientation dashed"),
    ("tensor_vs_deposition_angle",
     "Young's and shear moduli of the periodic cell's relaxed tensor versus deposition angle, "
     "random orientation dashed"),
    ("g0_vs_aspect_ratio", "G0 versus aspect ratio (random orientation)"),
    ("cn_vs_deposition_angle", "CN-particle and CN-sphere versus deposition angle"),
    ("cn_vs_aspect_ratio", "CN-particle and CN-sphere versus aspect ratio"),
    ("g0norm_vs_cn_particle", "G0/p0^(1/3) versus CN-particle, linear fit"),
    ("g0norm_vs_cn_sphere", "G0/p0^(1/3) versus CN-sphere, linear fit"),
    ("nu0_vs_cn_particle", "nu0 versus CN-particle, power fit"),
    ("nu0_vs_g0norm", "nu0 versus G0/p0^(1/3), power fit"),
    ("orientation_density", "Orientation density of long axes per deposition angle"),
    ("mobilised_friction", "Mobilised friction |Ft|/(mu Fn) of the contacts, per density"),
    ("g0norm_vs_cn_particle_by_limit",
     "Probe G0/p0^(1/3) versus CN-particle, coloured by the share of contacts at the limit"),
    ("size_effect", "e0, CNs, G0 and nu0 versus the number of clumps, and their ratios to the "
                    "largest specimen"),
)

FIT_TITLES = (
    ("G0_vs_p0", "G0 versus p0"),
    ("G0norm_vs_cn_particle", "G0/p0^(1/3) versus CN-particle"),
    ("G0norm_vs_cn_sphere", "G0/p0^(1/3) versus CN-sphere"),
    ("nu0_vs_cn_particle", "nu0 versus CN-particle"),
    ("nu0_vs_G0norm", "nu0 versus G0/p0^(1/3)"),
)

MISSING = "—"
UMASK = os.umask(0)
os.umask(UMASK)
FILE_MODE = 0o666 & ~UMASK


def num(row, key):
    value = row.get(key)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value) if math.isfinite(value) else None


def formatter(key, spec):
    def cell(row):
        value = num(row, key)
        return MISSING if value is None else format(value, spec)
    return cell


def percent(key):
    def cell(row):
        value = num(row, key)
        return MISSING if value is None else f"{100 * value:.1f} %"
    return cell


def orientation(row):
    angle = num(row, "deposition_angle_deg")
    if row.get("orientation") == "deposition" and angle is not None:
        return f"deposition {angle:g}°"
    return row.get("orientation") or MISSING


def g0_cell(row):
    """G0 with a mark where the probe flagged the response as not small-strain, or where the
    linear solve's sliding set did not settle."""
    value = num(row, "G0_MPa")
    if value is None:
        return MISSING
    marks = []
    if row.get("small_strain") is False:
        marks.append("not small-strain")
    if row.get("slip_converged") is False:
        marks.append("sliding set not settled")
    if row.get("probe_linear_gap"):
        marks.append(row["probe_linear_gap"])
    return f"{value:.1f}" + "".join(f" ({m})" for m in marks)


# The linear response must agree with the dynamic probe on the same specimen (DESIGN.md
# section 3; the tests hold settled specimens to 2 % in G0 and 0.02 in nu0). Beyond 5 % or 0.05,
# past what loose specimens' sliding sets have shown (2.6 %), the specimen is marked.
GAP_G0, GAP_NU0 = 0.05, 0.05


def with_probe_linear_gaps(rows):
    """Rows, those of a specimen whose probe and linear answers disagree carrying the gap."""
    by_specimen = {}
    for r in rows:
        by_specimen.setdefault(r.get("specimen"), {})[r.get("measurement")] = r
    gaps = {}
    for specimen, found in by_specimen.items():
        probe, linear = found.get("probe"), found.get("linear")
        if not (probe and linear):
            continue
        g_probe, g_linear = num(probe, "G0_MPa"), num(linear, "G0_MPa")
        if not g_probe or g_linear is None:
            continue
        gap = g_linear / g_probe - 1.0
        n_probe, n_linear = num(probe, "nu0"), num(linear, "nu0")
        nu_gap = None if n_probe is None or n_linear is None else n_linear - n_probe
        if abs(gap) > GAP_G0 or (nu_gap is not None and abs(nu_gap) > GAP_NU0):
            gaps[specimen] = (f"linear and probe differ: G0 {100 * gap:+.1f} %"
                              + ("" if nu_gap is None else f", nu0 {nu_gap:+.3f}"))
    return [dict(r, probe_linear_gap=gaps[r.get("specimen")])
            if r.get("specimen") in gaps and r.get("measurement") in ("probe", "linear")
            else r for r in rows]


def text(key):
    def cell(row):
        value = row.get(key)
        return MISSING if value is None else str(value)
    return cell


ROW_COLUMNS = (
    ("specimen", text("specimen")),
    ("series", text("series")),
    ("measurement", text("measurement")),
    ("AR", formatter("aspect_ratio", "g")),
    ("orientation", orientation),
    ("μ prep", formatter("friction_prep", "g")),
    ("prepared by", text("preparation_method")),
    ("p0 (kPa)", formatter("p0_kPa", "g")),
    ("e0 (-)", formatter("e0", ".4f")),
    ("CN-particle", formatter("cn_particle", ".3f")),
    ("CN-sphere", formatter("cn_sphere", ".3f")),
    ("CN-particle mech", formatter("cn_particle_mech", ".3f")),
    ("CN-sphere mech", formatter("cn_sphere_mech", ".3f")),
    ("G0 (MPa)", g0_cell),
    ("nu0 (-)", formatter("nu0", ".4f")),
    ("at limit (1 %)", percent("near_limit_1pct")),
    ("sliding at end", percent("sliding_fraction")),
    ("prepare (s)", formatter("prepare_wall_time_s", ".1f")),
    ("measure (s)", formatter("measure_wall_time_s", ".1f")),
)

FIT_COLUMNS = ("fit", "measurement", "density", "equation", "parameters ± standard error",
               "R² (fitted)", "R² (linear space)", "points", "skipped", "note")

SUMMARY_QUANTITIES = (("e0", "e0", ".4f"), ("cn_particle", "CN-particle", ".3f"),
                      ("cn_sphere", "CN-sphere", ".3f"), ("G0_MPa", "G0 (MPa)", ".1f"),
                      ("nu0", "nu0", ".4f"), ("near_limit_1pct", "at limit (1 %)", ".3f"))
SUMMARY_COLUMNS = (("series", "density", "measurement", "value", "n", "failed")
                   + tuple(f"{name} mean ± std" for _, name, _ in SUMMARY_QUANTITIES)
                   + ("G0 standard error (MPa)",))
CLAIM_COLUMNS = ("claim", "finding of the reference study", "measure", "value in this study",
                 "verdict", "rule")


def study_rows(study):
    """(key, value) of the study inputs, nested tables flattened to dotted keys
    (base.preparation.friction), lists as comma-separated values."""
    rows = []

    def add(prefix, value):
        if isinstance(value, dict):
            for key in sorted(value):
                add(f"{prefix}.{key}" if prefix else key, value[key])
            return
        if isinstance(value, list):
            value = ", ".join(MISSING if v is None else str(v) for v in value)
        rows.append((prefix, MISSING if value is None else str(value)))

    for key, value in study.items():
        add(key, value)
    return rows


def overview(results):
    """The paragraph a reader needs first: what was run, with how many seeds, what failed, and
    how long it took."""
    study, rows = results.get("study", {}), results.get("rows", [])
    specimens = sorted({r.get("specimen") for r in rows if r.get("specimen")})
    failed = sorted({r.get("specimen") for r in rows if r.get("error")})
    series = sorted({r.get("series") for r in rows if r.get("series")})
    measurements = sorted({r.get("measurement") for r in rows if r.get("measurement")})
    seeds = study.get("seeds")
    seeds_text = (f"seeds {', '.join(str(s) for s in seeds)}" if isinstance(seeds, list)
                  else "one seed")
    particles = sorted({r.get("particles") for r in rows if r.get("particles")})
    size = (f" of {', '.join(str(p) for p in particles)} clumps" if particles else "")
    failures = (f"{len(failed)} failed ({', '.join(failed)})" if failed
                else "none failed")
    crept = sorted({r.get("specimen") for r in rows if num(r, "crept_per_s") is not None})
    flagged = [r for r in rows if r.get("not_elastic")]
    notes = ""
    if crept:
        notes += (f" {len(crept)} still crept after their holds and were probed as they were, "
                  "their G0 with the creep's uncertainty (see Flagged measurements).")
    if flagged:
        kept = "kept in" if study.get("include_not_elastic") else "left out of"
        notes += (f" {len(flagged)} rows are not a small-strain elastic response and are {kept} "
                  "the fits, summary and claims (see Flagged measurements).")
    return (f"Study '{study.get('name', 'unnamed study')}' ({study.get('file', MISSING)}): "
            f"{len(specimens)} specimens{size} in the series {', '.join(series) or MISSING}, "
            f"{seeds_text}, measured by {', '.join(measurements) or MISSING} "
            f"({len(rows)} rows); {failures}.{notes} {wall_times(results)}")


FLAG_COLUMNS = ("specimen", "measurement", "G0 (MPa)", "creep uncertainty (MPa)", "nu0",
                "crept (1/s)", "not elastic")
FLAG_NOTE = ("A specimen that still creeps after the probe's holds (probe.max_holds) is probed "
             "as it is; the creep's gamma rate over the probe's is the uncertainty of its probe G0 "
             "(docs/modelling.md, \"Creep\"), and its linear solve measures the held state "
             "without creep. "
             "A row is not a small-strain elastic response when nu0 is negative, when G0 exceeds "
             "the all-sticking elastic G0 of the same state by more than 1 %, or when the probe's "
             "secant and least-squares G0 differ by more than 5 %: a packing that rearranges "
             "under the probe. Such rows stay in the per-realization table and are left out of "
             "the fits, the summary and the claims unless [study] include_not_elastic = true.")


REFERENCE_COLUMNS = ("source", "series", "value", "density", "quantity", "reference",
                     "g0lab (mean ± sem, n)", "g0lab / reference")
REFERENCE_NOTE = ("Each point of the study's reference file ([study] reference) beside g0lab's "
                  "mean over seeds for the same series, sweep value and density (the probe's "
                  "where the study probes, else the first measurement), and their ratio; the "
                  "figures draw the points. Empirical relations ([study] empirical) are drawn on "
                  "the G0-p0 and G0-e0 figures and compared here with the same measurement at "
                  "each pressure condition's mean e0 (docs/studies.md, \"Reference data\").")


def matching_conditions(results, series, value, density):
    """The summary's conditions of a series and sweep value (and density where given), the
    probe's first."""
    found = []
    for c in results.get("summary") or []:
        try:
            label = float(c.get("label"))
        except (TypeError, ValueError):
            continue
        if (c.get("series") == series and abs(label - value) <= 1e-9 * max(1.0, abs(value))
                and (not density or c.get("density") == density)):
            found.append(c)
    return sorted(found, key=lambda c: (c.get("measurement") != "probe",
                                        c.get("measurement") or "", c.get("density") or ""))


def reference_rows(results):
    """One row per reference point with a matching condition, then the empirical relations at
    each G0 condition of the pressure sweep."""
    table = []
    for p in results.get("reference") or []:
        for c in matching_conditions(results, p["series"], p["value"], p["density"])[:1]:
            stats = (c.get("statistics") or {}).get(p["quantity"], {})
            mean, sem, n = stats.get("mean"), stats.get("sem"), stats.get("n", 0)
            ref = f"{p['mean']:.4g}" + (f" ± {p['std']:.2g}" if p.get("std") is not None
                                         else "")
            mine = MISSING if mean is None else (
                f"{mean:.4g}" + (f" ± {sem:.2g}" if sem is not None else "") + f" ({n})")
            ratio = MISSING if mean is None or not p["mean"] else f"{mean / p['mean']:.3f}"
            table.append((p["source"], p["series"], f"{p['value']:g}",
                          c.get("density") or MISSING, p["quantity"], ref, mine, ratio))
    sweep_of = {r.get("series"): r.get("sweep") for r in results.get("rows", [])}
    measurements = {c.get("measurement") for c in results.get("summary") or []}
    primary = "probe" if "probe" in measurements else min(measurements, default=None)
    for name in results.get("study", {}).get("empirical") or []:
        for c in results.get("summary") or []:
            stats = c.get("statistics") or {}
            g0, e0 = stats.get("G0_MPa", {}).get("mean"), stats.get("e0", {}).get("mean")
            if (sweep_of.get(c.get("series")) != "p0" or c.get("measurement") != primary
                    or g0 is None or e0 is None):
                continue
            p0 = float(c.get("label"))
            predicted = empirical.hardin_richart_mpa(name, e0, p0)
            table.append((empirical.title(name), c.get("series"), c.get("label"), c.get("density") or MISSING,
                          f"G0_MPa ({c.get('measurement')})", f"{predicted:.4g} (e = {e0:.3f})",
                          f"{g0:.4g}", f"{g0 / predicted:.3f}"))
    return table


def flag_rows(rows):
    """The rows of crept specimens and the rows that are not a small-strain elastic response."""
    table = []
    for r in rows:
        crept = num(r, "crept_per_s")
        if crept is None and not r.get("not_elastic"):
            continue
        table.append((r.get("specimen") or MISSING, r.get("measurement") or MISSING,
                      formatter("G0_MPa", ".1f")(r), formatter("G0_creep_uncertainty_MPa", ".2g")(r),
                      formatter("nu0", ".3f")(r),
                      MISSING if crept is None else f"{crept:.3g}",
                      r.get("not_elastic") or "no"))
    return table


def fit_rows(fits):
    """One table row per fit of every measurement: equation, R^2 values, points or error."""
    primary = fits.get("measurement", "probe")
    per_measurement = [(primary, fits)]
    per_measurement += [(m, f) for m, f in fits.get("by_measurement", {}).items()
                        if m != primary]
    table = []
    for measurement, group in per_measurement:
        for key, title in FIT_TITLES:
            fit = group.get(key)
            if not isinstance(fit, dict):
                continue
            # G0_vs_p0 holds one fit per density unless it failed as a whole.
            per_density = key == "G0_vs_p0" and "error" not in fit
            items = sorted(fit.items()) if per_density else [(MISSING, fit)]
            for density, one in items:
                table.append(fit_row(title, measurement, density, one))
    return table


def fit_row(title, measurement, density, fit):
    def value(key, spec):
        v = num(fit, key)
        return MISSING if v is None else format(v, spec)

    def with_error(key, name):
        v, se = num(fit, key), num(fit, key + "_se")
        if v is None:
            return None
        return f"{name} = {v:.4g}" + ("" if se is None else f" ± {se:.2g}")

    power = "exponent" in fit
    note = fit.get("error") or ("R² fitted in log space" if power else "")
    names = (("coefficient", "A"), ("exponent", "n")) if power else (("slope", "slope"),
                                                                    ("intercept", "intercept"))
    parameters = ", ".join(p for p in (with_error(k, n) for k, n in names) if p) or MISSING
    return (title, measurement, density, fit.get("equation", MISSING), parameters,
            value("r2", ".4f"),
            value("r2_linear", ".4f") if power else MISSING, value("points", "g"),
            value("skipped", "g"), note)


def summary_rows(results):
    """One table row per condition of results.json's "summary": means with the seed scatter."""
    table = []
    for c in results.get("summary") or []:
        stats = c.get("statistics", {})

        def spread(key, spec):
            s = stats.get(key, {})
            mean, std = num(s, "mean"), num(s, "std")
            if mean is None:
                return MISSING
            return format(mean, spec) + ("" if std is None else " ± " + format(std, spec))

        g0_sem = num(stats.get("G0_MPa", {}), "sem")
        table.append([c.get("series", MISSING), c.get("density", MISSING),
                      c.get("measurement", MISSING), c.get("label", MISSING),
                      stats.get("G0_MPa", {}).get("n", 0), c.get("failed", 0)]
                     + [spread(key, spec) for key, _, spec in SUMMARY_QUANTITIES]
                     + [MISSING if g0_sem is None else f"{g0_sem:.1f}"])
    return table


TENSOR_COLUMNS = ("series", "density", "value", "n", "E_x", "E_y", "E_z", "G_yz", "G_xz", "G_xy",
                  "Zener ratio", "G_yz, G_xz, G_xy with the Coulomb limit", "affine / relaxed G")
TENSOR_NOTE = ("The stiffness tensor of the periodic specimens' cells (their linear solve's "
               "tensor.json), MPa, mean ± standard deviation over the seeds: the relaxed tensor's "
               "Young's and shear moduli (every contact sticking) and Zener ratio 2 C44 / "
               "(C11 - C12), 1 where isotropic; its shear moduli with the Coulomb limit (each "
               "strain followed to 1e-6 where contacts reach it); the affine estimate's mean shear "
               "modulus over the relaxed one's.")


def tensor_rows(results):
    """One row per condition whose linear rows carry a cell tensor."""
    table = []
    for c in results.get("summary") or []:
        stats = c.get("statistics", {})
        if c.get("measurement") != "linear" or not stats.get("E_x_MPa", {}).get("n"):
            continue

        def spread(key, spec=".1f"):
            s = stats.get(key, {})
            mean, std = num(s, "mean"), num(s, "std")
            if mean is None:
                return MISSING
            return format(mean, spec) + ("" if std is None else " ± " + format(std, spec))

        table.append([c.get("series", MISSING), c.get("density", MISSING),
                      c.get("label", MISSING), stats["E_x_MPa"]["n"]]
                     + [spread(f"{q}_MPa") for q in ("E_x", "E_y", "E_z", "G_yz", "G_xz", "G_xy")]
                     + [spread("zener_ratio", ".3f"),
                        ", ".join(spread(f"G_{p}_coulomb_MPa") for p in ("yz", "xz", "xy")),
                        spread("affine_shear_ratio", ".3f")])
    return table


SIZE_COLUMNS = ("density", "measurement", "clumps N", "n", "e0", "CN-particle", "CN-sphere",
                "G0 (MPa)", "nu0")
SIZE_QUANTITIES = (("e0", ".4f"), ("cn_particle", ".3f"), ("cn_sphere", ".3f"),
                   ("G0_MPa", ".1f"), ("nu0", ".4f"))
SIZE_NOTE = ("The particles sweep, over its series: per density and measurement, each mean over "
             "the seeds ± its standard error, and in brackets its ratio to the mean at the largest "
             "N ± the ratio's standard error (the two means' relative errors added in quadrature: "
             "independent specimens).")


def size_rows(results):
    """Per density, measurement and N of the particles sweep (which may span several series):
    the means with their standard errors and the ratio of each to its value at the largest N."""
    conditions = {}
    for c in results.get("summary") or []:
        if c.get("sweep") == "particles" and num(c, "value") is not None:
            conditions[(c.get("density", MISSING), c.get("measurement", MISSING),
                        num(c, "value"))] = c.get("statistics", {})
    table = []
    order = {"probe": 0, "linear": 1, "elastic": 2}
    for density, measurement, n in sorted(conditions, key=lambda k: (k[0], order.get(k[1], 3),
                                                                    k[1], k[2])):
        largest = max(v for d, m, v in conditions if (d, m) == (density, measurement))
        stats, reference = conditions[(density, measurement, n)], \
            conditions[(density, measurement, largest)]

        def cell(key, spec):
            mean, sem = num(stats.get(key, {}), "mean"), num(stats.get(key, {}), "sem")
            ref, ref_sem = (num(reference.get(key, {}), k) for k in ("mean", "sem"))
            if mean is None:
                return MISSING
            text = format(mean, spec) + ("" if sem is None else " ± " + format(sem, spec))
            if n == largest or not ref:
                return text
            ratio = mean / ref
            relative = [e / v for e, v in ((sem, mean), (ref_sem, ref)) if e is not None and v]
            error = ratio * math.sqrt(sum(r * r for r in relative)) if relative else None
            return text + f" ({ratio:.3f}" + ("" if error is None else f" ± {error:.3f}") + ")"

        table.append([density, measurement, f"{n:g}", stats.get("G0_MPa", {}).get("n", 0)]
                     + [cell(key, spec) for key, spec in SIZE_QUANTITIES])
    return table


WALL_LAYER_COLUMNS = ("density", "quantity", "bulk value X∞", "slope a", "R²", "points",
                      "X(N) / X∞ at the sweep's sizes")
WALL_LAYER_NOTE = ("A wall disturbs the packing within a few particles of it, so a walled "
                   "specimen's mean is X(N) = X∞ + a N^(-1/3) if that layer keeps its thickness: "
                   "the wall's share of the volume goes as N^(-1/3). Least squares over every "
                   "probe realization of the particles sweep (at least 3 sizes), with standard "
                   "errors; X∞ is the extrapolation to a specimen without walls, and holds only "
                   "as far as the points lie on the line (see R²).")


def wall_layer_rows(results):
    """Per density and quantity, X = X_inf + a N^(-1/3) fitted to the particles sweep's probe
    rows, and the ratio of the fitted value at each size to X_inf."""
    rows = [r for r in results.get("rows") or [] if r.get("sweep") == "particles"
            and (r.get("measurement") or "probe") == "probe" and not r.get("not_elastic")
            and num(r, "particles")]
    table = []
    for density in sorted({r.get("density") or MISSING for r in rows}):
        mine = [r for r in rows if (r.get("density") or MISSING) == density]
        sizes = sorted({num(r, "particles") for r in mine})
        if len(sizes) < 3:
            continue
        for key, spec in SIZE_QUANTITIES:
            points = [(num(r, "particles") ** (-1 / 3), num(r, key)) for r in mine
                      if num(r, key) is not None]
            n = len(points)
            if n < 3:
                continue
            mx, my = sum(x for x, _ in points) / n, sum(y for _, y in points) / n
            sxx = sum((x - mx) ** 2 for x, _ in points)
            slope = sum((x - mx) * (y - my) for x, y in points) / sxx
            bulk = my - slope * mx
            residual = sum((y - bulk - slope * x) ** 2 for x, y in points)
            total = sum((y - my) ** 2 for _, y in points)
            s2 = residual / (n - 2)
            bulk_se, slope_se = math.sqrt(s2 * (1 / n + mx * mx / sxx)), math.sqrt(s2 / sxx)
            ratios = ", ".join(f"{size:g}: {(bulk + slope * size ** (-1 / 3)) / bulk:.3f}"
                               for size in sizes) if bulk else MISSING
            table.append([density, key, f"{format(bulk, spec)} ± {format(bulk_se, spec)}",
                          f"{slope:.4g} ± {slope_se:.2g}",
                          f"{1 - residual / total:.3f}" if total > 0 else MISSING, n, ratios])
    return table


def claim_rows(results):
    return [[c.get("id", MISSING), c.get("claim", MISSING), c.get("measure", MISSING),
             c.get("value", MISSING), c.get("verdict", MISSING), c.get("rule", MISSING)]
            for c in results.get("claims") or []]


SUMMARY_NOTE = ("Per condition, over its realizations (seeds): n counts the measured G0 values, "
                "± is the sample standard deviation over the seeds; blank scatter means one "
                "realization.")
CLAIMS_NOTE = ("Each finding of the reference DEM study checked against this study's data. An "
               "estimate decides a bound when the estimate ± 2 standard errors lies wholly on one "
               "side of it; otherwise, or with a single realization, or when the series was not "
               "run, the verdict is inconclusive. The rules are in docs/studies.md.")


LIMIT_COLUMNS = ("specimen", "density", "AR", "p0 (kPa)",
                 "contacts within 0.1 % / 1 % / 5 % of the limit",
                 "kt within 1 %", "sliding at the probe's end", "G0 probe (MPa)",
                 "G0 Coulomb path (MPa)", "G0 elastic (MPa)", "elastic / probe")
LIMIT_NOTE = ("Contacts at the Coulomb limit, where the measurements start (the probe's held "
              "state): the share of clump-clump contacts with |Ft| within 0.1 %, 1 % and 5 % of "
              "mu Fn, and of their tangential stiffness kt within 1 %. The elastic G0 is the "
              "linear response with every contact sticking; the probe and the Coulomb path let "
              "contacts at the limit slide. docs/modelling.md says which one a laboratory G0 "
              "corresponds to.")


def limit_rows(rows):
    """One row per specimen with a mobilised-friction measure: its shares near the limit and
    its G0 by probe, Coulomb path and elastic solve."""
    by_specimen = {}
    for r in rows:
        by_specimen.setdefault(r.get("specimen"), {})[r.get("measurement") or "probe"] = r

    def g0(found, measurement, spec=".1f"):
        value = num(found.get(measurement, {}), "G0_MPa")
        return MISSING if value is None else format(value, spec)

    table = []
    for specimen, found in by_specimen.items():
        first = next(iter(found.values()))
        if num(first, "near_limit_1pct") is None:
            continue
        shares = " / ".join(percent(k)(first)
                            for k in ("near_limit_0.1pct", "near_limit_1pct", "near_limit_5pct"))
        probe = num(found.get("probe", {}), "G0_MPa")
        elastic = num(found.get("elastic", {}), "G0_MPa")
        ratio = MISSING if not probe or elastic is None else f"{elastic / probe:.3f}"
        table.append((specimen, first.get("density") or MISSING,
                      formatter("aspect_ratio", "g")(first), formatter("p0_kPa", "g")(first),
                      shares, percent("near_limit_kt_1pct")(first),
                      percent("sliding_fraction")(found.get("probe", {})),
                      g0(found, "probe"), g0(found, "linear"), g0(found, "elastic"), ratio))
    return table


def wall_times(results):
    """A sentence with the study's wall time and the summed per-specimen times."""
    study, rows = results.get("study", {}), results.get("rows", [])
    prepare = {}
    for row in rows:
        # Measurements of one specimen share its preparation: count it once.
        prepare.setdefault(row.get("specimen"), num(row, "prepare_wall_time_s") or 0.0)
    measure = sum(num(row, "measure_wall_time_s") or 0.0 for row in rows)
    total = num(study, "wall_time_s")
    total_text = "not recorded" if total is None else f"{total:.1f} s ({total / 3600:.2f} h)"
    return (f"Total wall time: {total_text}; summed over specimens: preparation "
            f"{sum(prepare.values()):.1f} s ({len(prepare)} specimens), measurement "
            f"{measure:.1f} s ({len(rows)} rows).")


def figures(results_dir):
    """(name, caption, png path) of the figures present, in the protocol's order first."""
    folder = os.path.join(results_dir, "figures")
    present = sorted(f[:-4] for f in os.listdir(folder)
                     if f.endswith(".png")) if os.path.isdir(folder) else []
    known = [(n, c) for n, c in FIGURE_CAPTIONS if n in present]
    others = [(n, n.replace("_", " ")) for n in present if n not in dict(FIGURE_CAPTIONS)]
    return [(n, c, os.path.join(folder, n + ".png")) for n, c in known + others]


def md_cell(value):
    return str(value).replace("|", "\\|").replace("\n", " ")


def md_table(header, rows):
    lines = ["| " + " | ".join(md_cell(h) for h in header) + " |",
             "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(md_cell(v) for v in row) + " |" for row in rows]
    return "\n".join(lines)


def html_table(header, rows):
    head = "".join(f"<th>{html.escape(str(h))}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(v))}</td>" for v in row) + "</tr>\n"
                   for row in rows)
    # A wide table scrolls in its own box, so the page stays as wide as the screen.
    return (f"<div class=\"table-box\"><table>\n<thead><tr>{head}</tr></thead>\n<tbody>\n"
            f"{body}</tbody>\n</table></div>")


def sections(results, figure_list):
    """The report's sections in the order a reader wants them: the claims, the figures, the
    summary over seeds and the fits, then the per-realization rows and the inputs. Each is
    (anchor, title, note, content): content is (header, rows) of a table, "figures", or text."""
    rows = with_probe_linear_gaps(results.get("rows", []))
    fits = fit_rows(results.get("fits") or {})
    size, wall_layer = size_rows(results), wall_layer_rows(results)  # sections only if any
    tensor = tensor_rows(results)
    return [
        ("claims", "Claims of the reference study", CLAIMS_NOTE,
         (CLAIM_COLUMNS, claim_rows(results))),
        ("figures", "Figures", "", "figures" if figure_list else
         "No figures: run plots/study_figures.py on this folder first."),
        ("summary", "Summary over seeds", SUMMARY_NOTE,
         (SUMMARY_COLUMNS, summary_rows(results))),
        *([("tensor", "Cell stiffness tensor", TENSOR_NOTE, (TENSOR_COLUMNS, tensor))]
          if tensor else []),
        *([("size", "Specimen size", SIZE_NOTE, (SIZE_COLUMNS, size))] if size else []),
        *([("wall-layer", "Wall layer", WALL_LAYER_NOTE, (WALL_LAYER_COLUMNS, wall_layer))]
          if wall_layer else []),
        ("fits", "Fits", "", (FIT_COLUMNS, fits) if fits else "No fits in results.json."),
        ("limit", "Contacts at the Coulomb limit", LIMIT_NOTE, (LIMIT_COLUMNS, limit_rows(rows))),
        ("reference", "Reference data", REFERENCE_NOTE,
         (REFERENCE_COLUMNS, reference_rows(results)) if reference_rows(results) else
         "No reference data: [study] reference and [study] empirical are not set."),
        ("flagged", "Flagged measurements", FLAG_NOTE,
         (FLAG_COLUMNS, flag_rows(rows)) if flag_rows(rows) else
         "No specimen crept after its holds, and every row is a small-strain elastic response."),
        ("rows", f"Results per realization ({len(rows)} rows)", "",
         ([h for h, _ in ROW_COLUMNS], [[cell(row) for _, cell in ROW_COLUMNS] for row in rows])),
        ("inputs", "Study inputs", "", (("input", "value"), study_rows(results.get("study", {})))),
    ]


def markdown(results, figure_list):
    study = results.get("study", {})
    parts = [f"# g0lab study report: {study.get('name', 'unnamed study')}", overview(results)]
    listed = sections(results, figure_list)
    parts.append("\n".join(f"- [{title}](#{anchor})" for anchor, title, _, _ in listed))
    for anchor, title, note, content in listed:
        parts.append(f"<a id=\"{anchor}\"></a>\n\n## {title}")
        if note:
            parts.append(note)
        if content == "figures":
            for name, caption, _ in figure_list:
                parts.append(f"### {caption}\n\n![{caption}](figures/{name}.png)\n\n"
                             f"[SVG](figures/{name}.svg)")
        elif isinstance(content, str):
            parts.append(content)
        else:
            parts.append(md_table(*content))
    return "\n\n".join(parts) + "\n"


STYLE = """
body { font-family: sans-serif; margin: 2em; color: #222; }
.table-box { overflow-x: auto; max-width: 100%; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.85em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.5em; text-align: left; }
th { background: #eee; }
tbody tr:nth-child(even) { background: #f8f8f8; }
figure { margin: 1.5em 0; }
img { max-width: 100%; }
figcaption { font-style: italic; }
p.overview { font-size: 1.05em; max-width: 60em; }
nav ol { columns: 2; max-width: 40em; }
"""


def html_report(results, figure_list):
    study = results.get("study", {})
    title = html.escape(f"g0lab study report: {study.get('name', 'unnamed study')}")
    listed = sections(results, figure_list)
    contents = "".join(f"<li><a href=\"#{anchor}\">{html.escape(name)}</a></li>"
                       for anchor, name, _, _ in listed)
    parts = [f"<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
             f"<title>{title}</title>\n<style>{STYLE}</style>\n</head>\n<body>",
             f"<h1>{title}</h1>",
             f"<p class=\"overview\">{html.escape(overview(results))}</p>",
             f"<nav><h2>Contents</h2><ol>{contents}</ol></nav>"]
    for anchor, name, note, content in listed:
        parts.append(f"<h2 id=\"{anchor}\">{html.escape(name)}</h2>")
        if note:
            parts.append(f"<p>{html.escape(note)}</p>")
        if content == "figures":
            for _, caption, path in figure_list:
                with open(path, "rb") as f:
                    data = base64.b64encode(f.read()).decode("ascii")
                caption = html.escape(caption)
                parts.append(f"<figure><img src=\"data:image/png;base64,{data}\" "
                             f"alt=\"{caption}\"><figcaption>{caption}</figcaption></figure>")
        elif isinstance(content, str):
            parts.append(f"<p>{html.escape(content)}</p>")
        else:
            parts.append(html_table(*content))
    parts.append("</body>\n</html>\n")
    return "\n".join(parts)


def write_atomically(path, content):
    """Writes through a temporary file in the same folder, so a reader sees old or new."""
    fd, temporary = tempfile.mkstemp(dir=os.path.dirname(path) or ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(content)
        os.chmod(temporary, FILE_MODE)  # mkstemp makes it private
        os.replace(temporary, path)
    except BaseException:
        os.unlink(temporary)
        raise


def write_report(results_dir):
    with open(os.path.join(results_dir, "results.json"), encoding="utf-8") as f:
        results = json.load(f)
    if not isinstance(results.get("rows"), list):
        raise ValueError("results.json has no \"rows\" list")
    figure_list = figures(results_dir)
    write_atomically(os.path.join(results_dir, "report.md"), markdown(results, figure_list))
    write_atomically(os.path.join(results_dir, "report.html"), html_report(results, figure_list))
    return figure_list


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results_dir", help="folder holding results.json and figures/")
    args = parser.parse_args()
    try:
        figure_list = write_report(args.results_dir)
    except (OSError, ValueError) as error:
        sys.exit(f"study_report.py: {error}")
    print(f"wrote report.md and report.html ({len(figure_list)} figures)")


if __name__ == "__main__":
    main()
