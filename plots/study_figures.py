#!/usr/bin/env python3
"""Figures of a g0lab study (DESIGN.md section 1) from RESULTS_DIR/results.json.

Usage: python3 plots/study_figures.py RESULTS_DIR [--measurement NAME]

Writes RESULTS_DIR/figures/NAME.png (150 dpi) and NAME.svg for every figure that the rows
support and prints what it wrote. A figure whose series is missing is skipped with a note, and
an earlier copy of it is removed so that the folder always matches results.json.

Rows of several measurements (dynamic "probe", "linear" response and its "elastic" answer with
no Coulomb limit) are drawn together, probe with filled markers, linear with open ones and
elastic with crosses, unless --measurement picks one.
"""

import argparse
import json
import math
import os
import sys
import tempfile

import empirical  # beside this script

try:
    import matplotlib
    import matplotlib.colors
    from matplotlib.figure import Figure
except ImportError:
    # A pyenv or virtualenv python3 may lack the system's matplotlib.
    sys.exit("study_figures.py needs matplotlib: install Debian's python3-matplotlib and "
             "run this script with the system interpreter, /usr/bin/python3")

DPI = 150
UMASK = os.umask(0)
os.umask(UMASK)
FILE_MODE = 0o666 & ~UMASK
DENSITY_ORDER = ("dense", "intermediate", "loose")
DENSITY_STYLE = {"dense": ("tab:blue", "o"),
                 "intermediate": ("tab:green", "^"),
                 "loose": ("tab:red", "s")}
OTHER_STYLE = ("tab:gray", "D")
FIT_LINE = {"linear": "--", "elastic": ":"}      # probe fits are solid
RANDOM_LINE = {"linear": "-.", "elastic": ":"}   # probe random-orientation values are dashed

G0_LABEL = r"$G_0$ (MPa)"
P0_LABEL = r"$p_0$ (kPa)"
E0_LABEL = r"$e_0$ (-)"
NORM_LABEL = r"$G_0/p_0^{1/3}$ (MPa/kPa$^{1/3}$)"
NU0_LABEL = r"$\nu_0$ (-)"
ANGLE_LABEL = "deposition angle (deg)"
AR_LABEL = "aspect ratio AR (-)"
CN_LABELS = {"cn_particle": "CN-particle (-)", "cn_sphere": "CN-sphere (-)"}


class Skip(Exception):
    """The rows do not hold the series of a figure."""


def num(row, key):
    """A finite number from a row, else None (missing, null or a failed measurement)."""
    value = row.get(key)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value) if math.isfinite(value) else None


def g0_norm(row):
    g0, p0 = num(row, "G0_MPa"), num(row, "p0_kPa")
    if g0 is None or p0 is None or p0 <= 0:
        return None
    return g0 / p0 ** (1 / 3)


def measurement_of(row):
    return row.get("measurement") or "probe"


def style(density, measurement):
    colour, marker = DENSITY_STYLE.get(density, OTHER_STYLE)
    if measurement == "elastic":  # the linear solve with no Coulomb limit
        return {"color": colour, "marker": "x", "markeredgecolor": colour}
    face = "none" if measurement == "linear" else colour
    return {"color": colour, "marker": marker, "markerfacecolor": face,
            "markeredgecolor": colour}


def grouped(rows, by_measurement=True):
    """(density, measurement, rows) in a stable order: dense, intermediate, loose, others."""
    groups = {}
    for row in rows:
        measurement = measurement_of(row) if by_measurement else "probe"
        groups.setdefault((row.get("density") or "unlabelled", measurement), []).append(row)

    def order(key):
        density, measurement = key
        rank = DENSITY_ORDER.index(density) if density in DENSITY_ORDER else len(DENSITY_ORDER)
        return (measurement != "probe", measurement, rank, density)

    return [(d, m, groups[(d, m)]) for d, m in sorted(groups, key=order)]


class Study:
    """The rows and fits of one results.json, restricted to the chosen measurement."""

    def __init__(self, results, measurement=None):
        rows = results.get("rows")
        if not isinstance(rows, list):
            raise ValueError("results.json has no \"rows\" list")
        if measurement is not None:
            rows = [r for r in rows if measurement_of(r) == measurement]
            if not rows:
                raise ValueError(f"no rows with measurement \"{measurement}\"")
        self.rows = rows
        self.fits = results.get("fits") or {}
        self.several = len({measurement_of(r) for r in rows}) > 1
        # Rows that are not a small-strain elastic response stay out of the figures, as out of
        # the fits, unless the study keeps them (include_not_elastic).
        keep_all = results.get("study", {}).get("include_not_elastic", False)
        self.measured = [r for r in rows if num(r, "G0_MPa") is not None
                         and (keep_all or not r.get("not_elastic"))]
        # The user's reference points and the empirical relations the study asks for.
        self.reference = results.get("reference") or []
        self.empirical = results.get("study", {}).get("empirical") or []
        # Microstructure does not depend on the measurement: one row per specimen.
        specimens = {}
        for row in rows:
            specimens.setdefault(row.get("specimen"), row)
        self.specimens = list(specimens.values())

    def label(self, density, measurement):
        return f"{density}, {measurement}" if self.several else density

    def fit(self, measurement, name, density=None):
        """A fit of results.json "fits" for one measurement, or None where there is none."""
        fits = self.fits
        if fits.get("measurement", "probe") != measurement:
            fits = fits.get("by_measurement", {}).get(measurement, {})
        fit = fits.get(name)
        if density is not None and isinstance(fit, dict):
            fit = fit.get(density)
        return fit if isinstance(fit, dict) and "error" not in fit else None


def sweep_rows(rows, sweep, key):
    selected = [r for r in rows if r.get("sweep") == sweep and num(r, key) is not None]
    if not selected:
        raise Skip(f"no rows with sweep \"{sweep}\" and {key}")
    return selected


def new_figure(panels=1, title=None):
    fig = Figure(figsize=(6.4 if panels == 1 else 10.0, 6.0), layout="constrained")
    axes = [fig.add_subplot(1, panels, i + 1) for i in range(panels)]
    if title:
        fig.suptitle(title)
    return fig, axes


def values_text(rows, key, unit=""):
    values = sorted({num(r, key) for r in rows if num(r, key) is not None})
    return ", ".join(f"{v:g}" for v in values) + unit


def fit_label(fit, prefix=""):
    """The equation and R^2, with the standard error of the exponent or slope where known."""
    power = "exponent" in fit
    kind = "R$^2$ (log)" if power else "R$^2$"
    key, name = ("exponent", "n") if power else ("slope", "slope")
    se = num(fit, key + "_se")
    error = "" if se is None else f", {name} ± {se:.2g}"
    return f"{prefix}{fit['equation']}{error}, {kind} = {fit['r2']:.3f}"


def draw_fit(ax, fit, xs, measurement, colour, prefix=""):
    """Draws a linear or power fit over the range of the points it was fitted to."""
    if fit is None or len(xs) < 2:
        return
    low, high, count = min(xs), max(xs), 60
    if "exponent" in fit:
        if low <= 0:
            return
        # Geometric spacing keeps the curve smooth on log axes.
        grid = [low * (high / low) ** (i / (count - 1)) for i in range(count)]
        ys = [fit["coefficient"] * x ** fit["exponent"] for x in grid]
    else:
        grid = [low + (high - low) * i / (count - 1) for i in range(count)]
        ys = [fit["slope"] * x + fit["intercept"] for x in grid]
    ax.plot(grid, ys, color=colour, linestyle=FIT_LINE.get(measurement, "-"), linewidth=1.2,
            label=fit_label(fit, prefix))



def legend_beside(ax):
    """The legend below the axes, never over the data (the constrained layout makes room for
    it); markers in two columns, the long fit labels one per line."""
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        ax.legend(fontsize=7.5, loc="upper center", bbox_to_anchor=(0.5, -0.13),
                  ncols=1 if max(len(t) for t in labels) > 40 else 2, frameon=False)


def finish_axes(ax, xlabel, ylabel):
    """Axis labels, legend and grid shared by every single-panel figure."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    legend_beside(ax)
    ax.grid(True, alpha=0.3)

def mean_and_std(values):
    """Mean and sample standard deviation (0 for a single value: no scatter to draw)."""
    mean = sum(values) / len(values)
    if len(values) < 2:
        return mean, 0.0
    return mean, math.sqrt(sum((v - mean) ** 2 for v in values) / (len(values) - 1))


def by_value(points):
    """[(x, [y, ...])] sorted by x: the realizations (seeds) of each condition."""
    groups = {}
    for x, y in points:
        groups.setdefault(x, []).append(y)
    return sorted(groups.items())


def draw_means(ax, points, label, s, measurement, linestyle=None):
    """The mean over realizations at each x with the seed standard deviation as error bars, the
    realizations themselves as faint points."""
    groups = by_value(points)
    if not groups:
        return
    if any(len(ys) > 1 for _, ys in groups):
        ax.plot([x for x, _ in points], [y for _, y in points], linestyle="none",
                color=s["color"], marker=s["marker"], markersize=3, alpha=0.3)
    stats = [mean_and_std(ys) for _, ys in groups]
    ax.errorbar([x for x, _ in groups], [m for m, _ in stats], yerr=[sd for _, sd in stats],
                label=label, capsize=3, linewidth=0.8,
                linestyle=linestyle or FIT_LINE.get(measurement, "-"), **s)


def plot_lines(ax, study, rows, x_key, y_of, by_measurement=True):
    """Means over seeds per density (and measurement) against x_key, with their scatter;
    random-orientation rows without x_key (those of a deposition series) as a horizontal line
    at their mean with a band of one standard deviation."""
    for density, measurement, group in grouped(rows, by_measurement):
        s = style(density, measurement)
        label = study.label(density, measurement) if by_measurement else density
        draw_means(ax, [(num(r, x_key), y_of(r)) for r in group
                        if num(r, x_key) is not None and y_of(r) is not None],
                   label, s, measurement)
        randoms = [y_of(r) for r in group if r.get("orientation") == "random"
                   and num(r, x_key) is None and y_of(r) is not None]
        if randoms:
            mean, std = mean_and_std(randoms)
            ax.axhline(mean, color=s["color"], linewidth=1,
                       linestyle=RANDOM_LINE.get(measurement, "--"), label=f"{label}, random")
            if std > 0:
                ax.axhspan(mean - std, mean + std, color=s["color"], alpha=0.1)


def g0_of(row):
    return num(row, "G0_MPa")


def draw_reference(ax, study, sweep, quantity):
    """The reference points of the series with this sweep and quantity, one marker per source,
    with their standard deviations."""
    sweep_of = {r.get("series"): r.get("sweep") for r in study.rows}
    points = [p for p in study.reference
              if sweep_of.get(p.get("series")) == sweep and p.get("quantity") == quantity]
    for k, source in enumerate(sorted({p["source"] for p in points})):
        mine = [p for p in points if p["source"] == source]
        ax.errorbar([p["value"] for p in mine], [p["mean"] for p in mine],
                    yerr=[p.get("std") or 0.0 for p in mine], linestyle="none",
                    marker="DPX*"[k % 4], markersize=7, fillstyle="none", color="black",
                    capsize=3, label=f"reference: {source}")


def draw_empirical(ax, study, rows, along):
    """Each empirical relation the study names, per density at that density's mean e0 (against
    p0) or mean p0 (against e0), over the range of the rows."""
    for name in study.empirical:
        for density, group in sorted(by_value([(r.get("density"), r) for r in rows])):
            e0 = [num(r, "e0") for r in group if num(r, "e0") is not None]
            p0 = [num(r, "p0_kPa") for r in group if num(r, "p0_kPa") is not None]
            if not e0 or not p0:
                continue
            if along == "p0":
                e, xs = sum(e0) / len(e0), sorted(set(p0))
                ys = [empirical.hardin_richart_mpa(name, e, x) for x in xs]
                what = f"e = {e:.3f}"
            else:
                p, xs = sum(p0) / len(p0), sorted(set(e0))
                ys = [empirical.hardin_richart_mpa(name, x, p) for x in xs]
                what = f"p0 = {p:.0f} kPa"
            # Dash-dots, apart from the fits' solid, dashed and dotted lines.
            dashes = "-." if name == "hardin-round" else (0, (4, 1.5, 1, 1.5, 1, 1.5))
            ax.plot(xs, ys, linestyle=dashes, linewidth=1.0, alpha=0.8,
                    color=style(density, "probe")["color"],
                    label=f"{empirical.title(name)}, {density} ({what})")


def plot_g0_vs_p0(study):
    rows = sweep_rows(study.measured, "p0", "p0_kPa")
    fig, (ax,) = new_figure(title=f"G0 versus p0, AR {values_text(rows, 'aspect_ratio')}")
    for density, measurement, group in grouped(rows):
        s = style(density, measurement)
        label = study.label(density, measurement)
        draw_means(ax, [(num(r, "p0_kPa"), g0_of(r)) for r in group], label, s, measurement,
                   linestyle="none")
        draw_fit(ax, study.fit(measurement, "G0_vs_p0", density),
                 [num(r, "p0_kPa") for r in group], measurement, s["color"], f"{label}: ")
    draw_reference(ax, study, "p0", "G0_MPa")
    draw_empirical(ax, study, rows, "p0")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(P0_LABEL)
    ax.set_ylabel(G0_LABEL)
    legend_beside(ax)
    ax.grid(True, which="both", alpha=0.3)
    return fig


def plot_g0_vs_e0(study):
    rows = sweep_rows(study.measured, "friction", "e0")
    fig, (ax,) = new_figure(
        title=f"G0 versus e0, AR {values_text(rows, 'aspect_ratio')}, "
              f"p0 {values_text(rows, 'p0_kPa', ' kPa')}")
    series = {}
    for row in rows:
        series.setdefault((measurement_of(row), num(row, "p0_kPa")), []).append(row)
    for (measurement, p0), group in sorted(series.items(),
                                           key=lambda i: (i[0][0] != "probe", i[0])):
        s = style("intermediate", measurement)
        label = f"p0 = {p0:g} kPa" + (f", {measurement}" if study.several else "")
        # One point per preparation friction: mean e0 and mean G0 over its seeds, with both
        # scatters; the realizations faint behind.
        conditions = by_value([(num(r, "friction_prep"), r) for r in group])
        means = sorted((mean_and_std([num(r, "e0") for r in rs]),
                        mean_and_std([g0_of(r) for r in rs]), friction)
                       for friction, rs in conditions)
        if any(len(rs) > 1 for _, rs in conditions):
            ax.plot([num(r, "e0") for r in group], [g0_of(r) for r in group], linestyle="none",
                    color=s["color"], marker=s["marker"], markersize=3, alpha=0.3)
        ax.errorbar([e[0] for e, _, _ in means], [g[0] for _, g, _ in means],
                    xerr=[e[1] for e, _, _ in means], yerr=[g[1] for _, g, _ in means],
                    label=label, capsize=3, linestyle=FIT_LINE.get(measurement, "-"),
                    linewidth=0.8, **s)
        for e, g, friction in means:
            if friction is not None:
                ax.annotate(rf"$\mu_{{prep}}$={friction:g}", (e[0], g[0]),
                            textcoords="offset points", xytext=(4, 4), fontsize=7)
    draw_empirical(ax, study, rows, "e0")
    finish_axes(ax, E0_LABEL, G0_LABEL)
    return fig


def plot_g0_vs_deposition_angle(study):
    rows = [r for r in study.measured if r.get("sweep") == "deposition_angle"]
    if not any(num(r, "deposition_angle_deg") is not None for r in rows):
        raise Skip("no rows with sweep \"deposition_angle\", a deposition angle and G0_MPa")
    fig, (ax,) = new_figure(
        title=f"G0 versus deposition angle, AR {values_text(rows, 'aspect_ratio')}, "
              f"p0 {values_text(rows, 'p0_kPa', ' kPa')}")
    plot_lines(ax, study, rows, "deposition_angle_deg", g0_of)
    draw_reference(ax, study, "deposition_angle", "G0_MPa")
    ax.set_xticks(range(0, 91, 15))
    finish_axes(ax, ANGLE_LABEL, G0_LABEL)
    return fig


# The cell tensor's moduli, one colour per axis (or shear plane).
TENSOR_PANELS = (
    ("Young's modulus E (MPa)", (("E_x_MPa", "E_x"), ("E_y_MPa", "E_y"), ("E_z_MPa", "E_z"))),
    ("shear modulus G (MPa)", (("G_yz_MPa", "G_yz"), ("G_xz_MPa", "G_xz"), ("G_xy_MPa", "G_xy"))),
)
TENSOR_STYLES = ({"color": "tab:blue", "marker": "o"}, {"color": "tab:green", "marker": "s"},
                 {"color": "tab:red", "marker": "^"})


def plot_tensor_vs_deposition_angle(study):
    """The anisotropy of the periodic cell's relaxed stiffness tensor against the deposition
    angle: its three Young's moduli and three shear moduli (the linear rows' tensor columns),
    means over seeds with their scatter; random orientation as horizontal lines."""
    rows = [r for r in study.measured if r.get("sweep") == "deposition_angle"
            and measurement_of(r) == "linear" and num(r, "E_x_MPa") is not None]
    if not any(num(r, "deposition_angle_deg") is not None for r in rows):
        raise Skip("no linear rows with sweep \"deposition_angle\", a deposition angle and a "
                   "cell tensor (E_x_MPa: a periodic specimen's)")
    fig, axes = new_figure(
        panels=2,
        title=f"Cell stiffness tensor versus deposition angle, AR "
              f"{values_text(rows, 'aspect_ratio')}, p0 {values_text(rows, 'p0_kPa', ' kPa')}")
    densities = sorted({r.get("density") for r in rows})
    for ax, (ylabel, columns) in zip(axes, TENSOR_PANELS):
        for (column, name), s in zip(columns, TENSOR_STYLES):
            for density in densities:
                group = [r for r in rows if r.get("density") == density]
                label = f"{density}: {name}" if len(densities) > 1 else name
                linestyle = "-" if density == "dense" else ":"
                draw_means(ax, [(num(r, "deposition_angle_deg"), num(r, column)) for r in group
                                if num(r, "deposition_angle_deg") is not None],
                           label, s, "linear", linestyle)
                randoms = [num(r, column) for r in group
                           if num(r, "deposition_angle_deg") is None]
                if randoms:
                    ax.axhline(mean_and_std(randoms)[0], color=s["color"], linewidth=0.8,
                               linestyle="--", label=f"{label}, random")
        ax.set_xticks(range(0, 91, 15))
        finish_axes(ax, ANGLE_LABEL, ylabel)
    return fig


def plot_g0_vs_aspect_ratio(study):
    rows = sweep_rows(study.measured, "aspect_ratio", "aspect_ratio")
    fig, (ax,) = new_figure(
        title=f"G0 versus aspect ratio, p0 {values_text(rows, 'p0_kPa', ' kPa')}")
    plot_lines(ax, study, rows, "aspect_ratio", g0_of)
    draw_reference(ax, study, "aspect_ratio", "G0_MPa")
    finish_axes(ax, AR_LABEL, G0_LABEL)
    return fig


def plot_cn(study, sweep, x_key, x_label, title):
    rows = [r for r in study.specimens if r.get("sweep") == sweep
            and num(r, "cn_particle") is not None]
    if not any(num(r, x_key) is not None for r in rows):
        raise Skip(f"no rows with sweep \"{sweep}\", {x_key} and cn_particle")
    fig, axes = new_figure(panels=2, title=title)
    for ax, key in zip(axes, ("cn_particle", "cn_sphere")):
        plot_lines(ax, study, rows, x_key, lambda r, k=key: num(r, k), by_measurement=False)
        draw_reference(ax, study, sweep, key)
        finish_axes(ax, x_label, CN_LABELS[key])
        if x_key == "deposition_angle_deg":
            ax.set_xticks(range(0, 91, 15))
    return fig


def plot_cn_vs_deposition_angle(study):
    return plot_cn(study, "deposition_angle", "deposition_angle_deg", ANGLE_LABEL,
                   "Coordination numbers versus deposition angle")


def plot_cn_vs_aspect_ratio(study):
    return plot_cn(study, "aspect_ratio", "aspect_ratio", AR_LABEL,
                   "Coordination numbers versus aspect ratio")


def plot_scatter_fit(study, x_of, y_of, fit_name, x_label, y_label, title):
    """Every measured row as a point (by density and measurement) with the study's fit."""
    fig, (ax,) = new_figure(title=title)
    plotted = False
    by_measurement = {}
    for density, measurement, group in grouped(study.measured):
        points = [(x_of(r), y_of(r)) for r in group
                  if x_of(r) is not None and y_of(r) is not None]
        if not points:
            continue
        plotted = True
        ax.plot([p[0] for p in points], [p[1] for p in points], linestyle="none",
                label=study.label(density, measurement), **style(density, measurement))
        by_measurement.setdefault(measurement, []).extend(p[0] for p in points)
    if not plotted:
        raise Skip("no rows with both quantities")
    for measurement, xs in by_measurement.items():
        fit = study.fit(measurement, fit_name)
        prefix = f"{measurement} fit: " if study.several else "fit: "
        draw_fit(ax, fit, xs, measurement, "black", prefix)
        skipped = fit.get("skipped") if fit is not None else None
        if skipped:
            ax.plot([], [], linestyle="none",
                    label=f"({skipped} row{'s' * (skipped != 1)} with $\\nu_0$ ≤ 0 not fitted)")
    finish_axes(ax, x_label, y_label)
    return fig


def plot_g0norm_vs_cn_particle(study):
    return plot_scatter_fit(study, lambda r: num(r, "cn_particle"), g0_norm,
                            "G0norm_vs_cn_particle", CN_LABELS["cn_particle"], NORM_LABEL,
                            "Normalised G0 versus CN-particle")


def plot_g0norm_vs_cn_sphere(study):
    return plot_scatter_fit(study, lambda r: num(r, "cn_sphere"), g0_norm,
                            "G0norm_vs_cn_sphere", CN_LABELS["cn_sphere"], NORM_LABEL,
                            "Normalised G0 versus CN-sphere")


def plot_nu0_vs_cn_particle(study):
    return plot_scatter_fit(study, lambda r: num(r, "cn_particle"), lambda r: num(r, "nu0"),
                            "nu0_vs_cn_particle", CN_LABELS["cn_particle"], NU0_LABEL,
                            "Poisson's ratio versus CN-particle")


def plot_nu0_vs_g0norm(study):
    return plot_scatter_fit(study, g0_norm, lambda r: num(r, "nu0"), "nu0_vs_G0norm",
                            NORM_LABEL, NU0_LABEL, "Poisson's ratio versus normalised G0")


def rose(row):
    """(left edges, widths in rad, density in 1/rad) of the long axes projected on x-z."""
    histogram = row.get("orientation_histogram") or {}
    edges = histogram.get("xz_projection_edges_deg")
    counts = histogram.get("xz_projection")
    if not edges or not counts or len(edges) != len(counts) + 1 or sum(counts) <= 0:
        return None
    widths = [math.radians(b - a) for a, b in zip(edges, edges[1:])]
    density = [c / (sum(counts) * w) for c, w in zip(counts, widths)]
    return [math.radians(a) for a in edges[:-1]], widths, density


def plot_orientation_density(study):
    rows = [r for r in study.specimens
            if r.get("sweep") == "deposition_angle" and rose(r) is not None]
    if not rows:
        raise Skip("no rows with sweep \"deposition_angle\" and an orientation_histogram")
    angles = sorted({num(r, "deposition_angle_deg") for r in rows
                     if num(r, "deposition_angle_deg") is not None})
    columns = angles + ([None] if any(num(r, "deposition_angle_deg") is None
                                      for r in rows) else [])
    densities = [d for d, _, _ in grouped(rows, by_measurement=False)]
    # One radial scale for all panels, so that the panels compare.
    top = max(max(rose(r)[2]) for r in rows)
    fig = Figure(figsize=(1.7 * len(columns) + 0.4, 1.9 * len(densities) + 0.6),
                 layout="constrained")
    fig.suptitle("Orientation density of long axes in the x-z plane (1/rad)", fontsize=10)
    for i, density in enumerate(densities):
        for j, angle in enumerate(columns):
            ax = fig.add_subplot(len(densities), len(columns), i * len(columns) + j + 1,
                                 projection="polar")
            match = [r for r in rows if (r.get("density") or "unlabelled") == density
                     and num(r, "deposition_angle_deg") == angle]
            name = "random" if angle is None else f"{angle:g}°"
            ax.set_title(f"{density}, {name}", fontsize=8)
            ax.set_xticks([0, math.pi / 2, math.pi, 3 * math.pi / 2], ["x", "z", "", ""],
                          fontsize=7)
            ax.set_ylim(0, 1.05 * top)
            ax.set_yticklabels([])
            if not match:
                continue
            lefts, widths, values = rose(match[0])
            colour = style(density, "probe")["color"]
            # Axes have no sense, so each bin shows at theta and theta + 180 degrees.
            ax.bar(lefts + [a + math.pi for a in lefts], values * 2, width=widths * 2,
                   align="edge", color=colour, alpha=0.6, edgecolor=colour, linewidth=0.4)
            if angle is not None:
                for theta in (math.radians(angle), math.radians(angle) + math.pi):
                    ax.plot([theta, theta], [0, top], color="black", linewidth=0.8)
    return fig


def limit_histogram(row):
    """(bin edges, fraction of contacts per bin) of |Ft|/(mu Fn), or None."""
    edges, counts = row.get("mobilised_friction_bin_edges"), row.get("mobilised_friction_histogram")
    if not edges or not counts or len(edges) != len(counts) + 1 or sum(counts) <= 0:
        return None
    return edges, [c / sum(counts) for c in counts]


def plot_mobilised_friction(study):
    """Per density, the mean over its specimens of the share of contacts per bin of m."""
    rows = [r for r in study.specimens if limit_histogram(r) is not None]
    if not rows:
        raise Skip("no rows with a mobilised_friction_histogram")
    fig, (ax,) = new_figure(title="Mobilised friction at the start of the measurements")
    for density, _, group in grouped(rows, by_measurement=False):
        histograms = [limit_histogram(r) for r in group]
        edges = histograms[0][0]
        shares = [sum(h[1][k] for h in histograms) / len(histograms)
                  for k in range(len(edges) - 1)]
        colour = style(density, "probe")["color"]
        within = [num(r, "near_limit_1pct") for r in group if num(r, "near_limit_1pct") is not None]
        at_limit = f", {100 * sum(within) / len(within):.1f} % within 1 % of it" if within else ""
        ax.stairs(shares, edges, color=colour, linewidth=1.4,
                  label=f"{density} ({len(group)} specimens{at_limit})")
    ax.set_yscale("log")
    finish_axes(ax, r"$|F_t| / (\mu F_n)$ (-)", "share of the clump-clump contacts (-)")
    return fig


def plot_g0norm_vs_cn_by_limit(study):
    """The probe's G0/p0^(1/3) against CN-particle, coloured by the share of contacts at the
    Coulomb limit where the probe starts."""
    rows = [r for r in study.measured if measurement_of(r) == "probe"
            and num(r, "cn_particle") is not None and g0_norm(r) is not None
            and num(r, "near_limit_1pct") is not None]
    if not rows:
        raise Skip("no probe rows with near_limit_1pct")
    fig, (ax,) = new_figure(title="Normalised G0 versus CN-particle, by contacts at the limit")
    top = max(num(r, "near_limit_1pct") for r in rows)
    norm = matplotlib.colors.Normalize(vmin=0.0, vmax=max(top, 1e-3))
    for density, _, group in grouped(rows, by_measurement=False):
        marker = style(density, "probe")["marker"]
        points = ax.scatter([num(r, "cn_particle") for r in group], [g0_norm(r) for r in group],
                            c=[num(r, "near_limit_1pct") for r in group], cmap="viridis",
                            norm=norm, marker=marker, edgecolors="black", linewidths=0.5,
                            label=density)
    fig.colorbar(points, ax=ax, label="share of contacts within 1 % of the limit (-)")
    finish_axes(ax, CN_LABELS["cn_particle"], NORM_LABEL)
    return fig


SIZE_QUANTITIES = (("e0", E0_LABEL), ("cn_particle", CN_LABELS["cn_particle"]),
                   ("cn_sphere", CN_LABELS["cn_sphere"]), ("G0_MPa", G0_LABEL),
                   ("nu0", NU0_LABEL))


RATIO_LINES = {"G0_MPa": ("-", "o", "G0"), "e0": ("-.", "^", "e0"),
               "cn_particle": ("--", "s", "CN-particle"), "nu0": (":", "x", "nu0")}


def plot_size_effect(study):
    """e0, the CNs, G0 and nu0 against the number of clumps (means over seeds with their
    scatter), and each mean as a ratio to its value at the largest N, per density and
    measurement. A particles sweep may be split over several series (one per N)."""
    rows = sweep_rows(study.measured, "particles", "particles")
    if len({num(r, "particles") for r in rows}) < 2:
        raise Skip("the particles sweep has fewer than 2 sizes")
    fig = Figure(figsize=(12.0, 7.5), layout="constrained")
    fig.suptitle(f"Specimen size: AR {values_text(rows, 'aspect_ratio')}, "
                 f"p0 {values_text(rows, 'p0_kPa', ' kPa')}")
    axes = [fig.add_subplot(2, 3, k + 1) for k in range(6)]
    ratio_ax = axes[-1]
    sizes = sorted({num(r, "particles") for r in rows})
    for ax, (key, label) in zip(axes, SIZE_QUANTITIES):
        # e0 and the CNs are the specimen's, the same for every measurement: drawn once.
        by_measurement = key in ("G0_MPa", "nu0")
        plot_lines(ax, study, rows if by_measurement else
                   [r for r in rows if measurement_of(r) == measurement_of(rows[0])],
                   "particles", lambda r, k=key: num(r, k), by_measurement)
        ax.set_ylabel(label)
    # The ratios of the probe's rows (the linear G0 lies on the probe's, the elastic one is drawn
    # against N in its own panel): colour by density, line by quantity.
    for density, measurement, group in grouped(rows):
        if measurement != "probe":
            continue
        colour = style(density, measurement)["color"]
        for key, line in RATIO_LINES.items():
            means = {n: mean_and_std(ys)[0] for n, ys in
                     by_value([(num(r, "particles"), num(r, key)) for r in group
                               if num(r, key) is not None])}
            if not means or not means[max(means)]:
                continue
            ns = sorted(means)
            ratio_ax.plot(ns, [means[n] / means[ns[-1]] for n in ns], color=colour,
                          linestyle=line[0], marker=line[1], label=f"{density}: {line[2]}")
    ratio_ax.axhline(1.0, color="black", linewidth=0.6)
    ratio_ax.set_ylabel(f"mean / mean at N = {sizes[-1]:g} (-)")
    for ax in axes:
        ax.set_xscale("log")
        ax.set_xticks(sizes, [f"{n:g}" for n in sizes])
        ax.minorticks_off()
        ax.set_xlabel("clumps N (-)")
        ax.grid(True, alpha=0.3)
    for ax in axes[:-1]:
        handles, labels = ax.get_legend_handles_labels()
        if handles:
            ax.legend(fontsize=7)
    ratio_ax.legend(fontsize=6.5, ncols=2, loc="best")
    return fig


FIGURES = (
    ("g0_vs_p0", plot_g0_vs_p0),
    ("g0_vs_e0", plot_g0_vs_e0),
    ("g0_vs_deposition_angle", plot_g0_vs_deposition_angle),
    ("tensor_vs_deposition_angle", plot_tensor_vs_deposition_angle),
    ("g0_vs_aspect_ratio", plot_g0_vs_aspect_ratio),
    ("cn_vs_deposition_angle", plot_cn_vs_deposition_angle),
    ("cn_vs_aspect_ratio", plot_cn_vs_aspect_ratio),
    ("g0norm_vs_cn_particle", plot_g0norm_vs_cn_particle),
    ("g0norm_vs_cn_sphere", plot_g0norm_vs_cn_sphere),
    ("nu0_vs_cn_particle", plot_nu0_vs_cn_particle),
    ("nu0_vs_g0norm", plot_nu0_vs_g0norm),
    ("orientation_density", plot_orientation_density),
    ("mobilised_friction", plot_mobilised_friction),
    ("g0norm_vs_cn_particle_by_limit", plot_g0norm_vs_cn_by_limit),
    ("size_effect", plot_size_effect),
)


def save(fig, path, fmt):
    """Saves through a temporary file so that a reader never sees half a figure."""
    fd, temporary = tempfile.mkstemp(dir=os.path.dirname(path), suffix="." + fmt)
    os.close(fd)
    try:
        fig.savefig(temporary, format=fmt, dpi=DPI)
        os.chmod(temporary, FILE_MODE)  # mkstemp makes it private
        os.replace(temporary, path)
    except BaseException:
        os.unlink(temporary)
        raise


def write_figures(results_dir, measurement=None):
    """Writes the figures the rows support; returns the names written."""
    with open(os.path.join(results_dir, "results.json"), encoding="utf-8") as f:
        study = Study(json.load(f), measurement)
    figures_dir = os.path.join(results_dir, "figures")
    os.makedirs(figures_dir, exist_ok=True)
    written = []
    for name, plot in FIGURES:
        paths = [os.path.join(figures_dir, f"{name}.{fmt}") for fmt in ("png", "svg")]
        try:
            fig = plot(study)
        except Skip as reason:
            print(f"skipped {name}: {reason}")
            for path in paths:
                if os.path.exists(path):
                    os.unlink(path)
            continue
        for path, fmt in zip(paths, ("png", "svg")):
            save(fig, path, fmt)
        written.append(name)
        print(f"wrote figures/{name}.png and figures/{name}.svg")
    return written


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results_dir", help="folder holding results.json")
    parser.add_argument("--measurement", help="plot only this measurement (probe, linear)")
    args = parser.parse_args()
    matplotlib.use("Agg")
    try:
        written = write_figures(args.results_dir, args.measurement)
    except (OSError, ValueError) as error:
        sys.exit(f"study_figures.py: {error}")
    print(f"{len(written)} figures written: {', '.join(written)}")


if __name__ == "__main__":
    main()
