"""End-to-end tests of plots/study_figures.py and plots/study_report.py on synthetic results.

Run with the interpreter that has Debian's matplotlib:
    /usr/bin/python3 -m unittest discover -s tests/plots
"""

import importlib.util
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

PLOTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "plots")
sys.path.insert(0, PLOTS)  # the scripts import their shared module (empirical.py)
FIGURES = ("g0_vs_p0", "g0_vs_e0", "g0_vs_deposition_angle", "tensor_vs_deposition_angle",
           "g0_vs_aspect_ratio",
           "cn_vs_deposition_angle", "cn_vs_aspect_ratio", "g0norm_vs_cn_particle",
           "g0norm_vs_cn_sphere", "nu0_vs_cn_particle", "nu0_vs_g0norm", "orientation_density",
           "mobilised_friction", "g0norm_vs_cn_particle_by_limit", "size_effect")
HAVE_MATPLOTLIB = importlib.util.find_spec("matplotlib") is not None

# Synthetic material laws, loosely those of dense and loose AR 1.5 specimens.
LAWS = {"dense": {"A": 20.0, "n": 0.5, "e0": 0.56, "cn": 5.6},
        "loose": {"A": 12.0, "n": 0.52, "e0": 0.70, "cn": 4.6}}


def histogram(angle):
    """Long-axis counts peaked at the deposition angle, flat for random orientation."""
    def peak(centre, edges):
        if angle is None:
            return [100] * (len(edges) - 1)
        return [int(10 + 300 * math.exp(-(((a + b) / 2 - centre) / 12) ** 2))
                for a, b in zip(edges, edges[1:])]
    quarter, half = list(range(0, 91, 10)), list(range(0, 181, 10))
    return {"bin_edges_deg": quarter, "angle_to_x": peak(angle or 0, quarter),
            "xz_projection_edges_deg": half, "xz_projection": peak(angle or 0, half)}


def row(sweep, density, p0=500.0, ar=1.5, angle=None, orientation="random",
        friction=None, measurement="probe", name=None, particles=500, series=None):
    law = LAWS.get(density, {"A": 16.0, "n": 0.5, "e0": 0.63, "cn": 5.1})
    cn = law["cn"] + 0.3 * (ar - 1.5) + 0.2 * math.log10(p0 / 500)
    g0 = law["A"] * p0 ** law["n"] * {"linear": 1.02, "elastic": 1.04}.get(measurement, 1.0)
    specimen = name or f"{sweep}-{density}-p{p0:g}-ar{ar:g}-{angle}"
    return {"specimen": specimen, "series": series or sweep + "_series", "sweep": sweep,
            "measurement": measurement, "density": density, "aspect_ratio": ar,
            "orientation": orientation, "deposition_angle_deg": angle,
            "friction_prep": 0.0 if density == "dense" else 0.5 if friction is None
            else friction,
            "p0_kPa": p0, "particles": particles, "seed": 1, "e0": law["e0"],
            "cn_particle": cn, "cn_sphere": 2.1 * cn, "cn_particle_mech": cn + 0.2,
            "cn_sphere_mech": 2.1 * cn + 0.3, "G0_MPa": g0,
            "nu0": 0.05 + 0.02 * (6 - cn), "orientation_anisotropy": 0.1,
            "orientation_histogram": histogram(angle if orientation == "deposition" else None),
            "prepare_wall_time_s": 12.5, "measure_wall_time_s": 3.25,
            **limit_columns(density)}


def limit_columns(density):
    """Loose specimens with a fifth of their contacts at the Coulomb limit, dense ones with none."""
    at_limit = 0.2 if density == "loose" else 0.0
    counts = [50] * 19 + [int(1000 * at_limit)]
    return {"limit_state": "probe_start", "mobilised_friction_mean": 0.3 + at_limit,
            "near_limit_0.1pct": 0.8 * at_limit, "near_limit_1pct": at_limit,
            "near_limit_5pct": 1.2 * at_limit, "near_limit_kt_1pct": 0.9 * at_limit,
            "mobilised_friction_bin_edges": [k / 20 for k in range(21)],
            "mobilised_friction_histogram": counts}


def synthetic_rows():
    rows = []
    for density in ("dense", "loose"):
        for p0 in (100.0, 200.0, 500.0, 1000.0, 2000.0):
            rows.append(row("p0", density, p0=p0))
        for angle in range(0, 91, 15):
            rows.append(row("deposition_angle", density, angle=float(angle),
                            orientation="deposition"))
        rows.append(row("deposition_angle", density))
        for ar in (1.0, 1.25, 1.5, 1.75, 2.0, 2.5):
            rows.append(row("aspect_ratio", density, ar=ar))
        # A particles sweep split in two series, the largest size on its own.
        for n in (500, 1000, 4000):
            r = row("particles", density, particles=n, name=f"size-{density}-{n}",
                    series="size-4000" if n == 4000 else "size")
            r["G0_MPa"] *= 1 - 100 / n
            rows.append(r)
    for i, friction in enumerate((0.0, 0.1, 0.2, 0.3, 0.4, 0.525)):
        density = "dense" if i == 0 else "loose" if friction >= 0.5 else "intermediate"
        r = row("friction", density, friction=friction, name=f"friction-{friction:g}")
        r["e0"] = 0.56 + 0.3 * friction
        r["G0_MPa"] *= 1 - 0.6 * friction
        rows.append(r)
    # The periodic cell's tensor of the dense deposition series, on its linear rows: stiffer
    # along the deposition direction.
    for angle in (0.0, 45.0, 90.0, None):
        r = row("deposition_angle", "dense", angle=angle, measurement="linear",
                orientation="random" if angle is None else "deposition")
        c = math.cos(math.radians(angle if angle is not None else 54.7)) ** 2
        for axis, share in (("x", c), ("y", 0.5 * (1 - c)), ("z", 1 - c)):
            r[f"E_{axis}_MPa"] = 1400.0 + 400.0 * share
        for plane in ("yz", "xz", "xy"):
            r[f"G_{plane}_MPa"] = 670.0 + (30.0 if plane == "xz" else 0.0)
        rows.append(r)
    # The linear solve's elastic answer (no Coulomb limit) for the dense pressure series.
    for p0 in (100.0, 200.0, 500.0, 1000.0, 2000.0):
        rows.append(row("p0", "dense", p0=p0, measurement="elastic",
                        name=f"p0-dense-p{p0:g}-ar1.5-None"))
    # The linear-response solver measured the dense pressure series too.
    for p0 in (100.0, 200.0, 500.0, 1000.0, 2000.0):
        rows.append(row("p0", "dense", p0=p0, measurement="linear",
                        name=f"p0-dense-p{p0:g}-ar1.5-None"))
    # A negative Poisson's ratio, left out of the nu0 power fits, from a probe that flagged its
    # response as not small-strain.
    rows[0]["nu0"] = -0.01
    rows[0]["small_strain"] = False
    # A linear solve whose sliding set did not settle on a path increment.
    rows[-1]["slip_converged"] = False
    # A specimen whose linear answer is far from its probe's (both rows get marked).
    rows[-2]["G0_MPa"] *= 1.5
    return rows


def power_fit(a, n, points, r2=0.998, skipped=None, y="G0", x="p0"):
    fit = {"coefficient": a, "exponent": n, "r2": r2, "r2_linear": r2 - 0.001,
           "points": points, "units": "", "equation": f"{y} = {a:g} {x}^{n:g}"}
    if skipped is not None:
        fit["skipped"] = skipped
    return fit


def linear_fit(slope, intercept, points, x):
    return {"slope": slope, "intercept": intercept, "r2": 0.91, "points": points, "units": "",
            "equation": f"G0/p0^(1/3) = {slope:g} {x} - {-intercept:g}"}


def fits_of(a_dense, points):
    return {"G0_vs_p0": {"dense": power_fit(a_dense, 0.5, 5),
                         "loose": power_fit(12, 0.52, 5),
                         "intermediate": {"error": "G0_vs_p0 intermediate: power fit: "
                                                   "needs at least 2 points, got 1"}},
            "G0norm_vs_cn_particle": linear_fit(18.0, -40.0, points, "CN_particle"),
            "G0norm_vs_cn_sphere": linear_fit(8.5, -40.0, points, "CN_sphere"),
            "nu0_vs_cn_particle": power_fit(0.5, -1.2, points - 1, 0.8, 1, "nu0",
                                            "CN_particle"),
            "nu0_vs_G0norm": power_fit(3.0, -0.9, points - 1, 0.7, 1, "nu0",
                                       "(G0/p0^(1/3))")}


def synthetic_results():
    rows = synthetic_rows()
    probe = sum(r["measurement"] == "probe" for r in rows)
    fits = fits_of(20.0, probe)
    fits["measurement"] = "probe"
    linear = fits_of(20.4, 5)
    linear["G0_vs_p0"] = {"dense": power_fit(20.4, 0.5, 5)}
    fits["by_measurement"] = {"probe": dict(fits), "linear": linear}
    return {"study": {"name": "synthetic", "file": "studies/synthetic.toml",
                      "wall_time_s": 1234.5, "threads": 2, "created": "2024-01-01T00:00:00Z"},
            "rows": rows, "fits": fits}


def run_script(name, *args):
    return subprocess.run([sys.executable, os.path.join(PLOTS, name), *args],
                          capture_output=True, text=True, check=True, timeout=300).stdout


@unittest.skipUnless(HAVE_MATPLOTLIB, f"{sys.executable} has no matplotlib; run the tests "
                                      "with /usr/bin/python3 (Debian's python3-matplotlib)")
class FullStudy(unittest.TestCase):
    """Every series present: every figure, and a report that shows all of it."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.dir = cls.tmp.name
        cls.results = synthetic_results()
        with open(os.path.join(cls.dir, "results.json"), "w", encoding="utf-8") as f:
            json.dump(cls.results, f)
        cls.figures_out = run_script("study_figures.py", cls.dir)
        cls.report_out = run_script("study_report.py", cls.dir)
        with open(os.path.join(cls.dir, "report.md"), encoding="utf-8") as f:
            cls.md = f.read()
        with open(os.path.join(cls.dir, "report.html"), encoding="utf-8") as f:
            cls.html = f.read()

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_every_figure_is_written_as_png_and_svg(self):
        for name in FIGURES:
            with open(os.path.join(self.dir, "figures", name + ".png"), "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n", name)
            with open(os.path.join(self.dir, "figures", name + ".svg"), encoding="utf-8") as f:
                self.assertIn("<svg", f.read(), name)
            self.assertIn(f"figures/{name}.png", self.figures_out)
        self.assertNotIn("skipped", self.figures_out)
        self.assertIn(f"{len(FIGURES)} figures written", self.figures_out)

    def test_html_is_self_contained(self):
        self.assertEqual(self.html.count("data:image/png;base64,"), len(FIGURES))
        self.assertNotIn("http://", self.html)
        self.assertNotIn("https://", self.html)
        self.assertNotIn("<script", self.html)
        self.assertNotIn("<link", self.html)

    def test_markdown_lists_every_row_and_figure(self):
        lines = self.md.splitlines()
        for r in self.results["rows"]:
            prefix = f"| {r['specimen']} | {r['series']} | {r['measurement']} |"
            self.assertEqual(sum(line.startswith(prefix) for line in lines), 1, prefix)
        self.assertIn(f"## Results per realization ({len(self.results['rows'])} rows)", self.md)
        flagged = [line for line in lines if "(not small-strain)" in line]
        self.assertEqual(len(flagged), 1)
        self.assertTrue(flagged[0].startswith(f"| {self.results['rows'][0]['specimen']} |"))
        unsettled = [line for line in lines if "(sliding set not settled)" in line]
        self.assertEqual(len(unsettled), 1)
        last = self.results["rows"][-1]
        self.assertTrue(unsettled[0].startswith(
            f"| {last['specimen']} | {last['series']} | {last['measurement']} |"))
        for name in FIGURES:
            self.assertIn(f"(figures/{name}.png)", self.md)

    def test_contacts_at_the_limit_per_specimen_with_the_elastic_ratio(self):
        section = self.md.split("## Contacts at the Coulomb limit")[1].split("## ")[0]
        self.assertIn("| p0-dense-p500-ar1.5-None | dense | 1.5 | 500 | 0.0 % / 0.0 % / 0.0 % | "
                      "0.0 % | — | 447.2 | 456.2 | 465.1 | 1.040 |", section)
        self.assertIn("| aspect_ratio-loose-p500-ar2.5-None | loose | 2.5 | 500 | "
                      "16.0 % / 20.0 % / 24.0 % | 18.0 % | — | ", section)
        self.assertIn("Contacts at the Coulomb limit", self.html)

    def test_a_gap_between_linear_and_probe_marks_both_rows(self):
        mark = "(linear and probe differ: G0 +53.0 %, nu0 +0.000)"
        gapped = [line for line in self.md.splitlines() if mark in line]
        self.assertEqual(len(gapped), 2)  # the 2 % of the other linear rows is no gap
        for line, measurement in zip(gapped, ("probe", "linear")):
            self.assertTrue(line.startswith(f"| p0-dense-p1000-ar1.5-None | p0_series | "
                                            f"{measurement} |"), line)
        self.assertEqual(self.html.count(mark), 2)

    def test_reports_lead_with_what_was_run_then_claims_figures_and_summary(self):
        # A reader comes for the findings: the rows and the inputs come last.
        order = ["## Claims of the reference study", "## Figures", "## Summary over seeds",
                 "## Fits", "## Contacts at the Coulomb limit", "## Reference data",
                 "## Flagged measurements",
                 "## Results per realization",
                 "## Study inputs"]
        at = [self.md.index(h) for h in order]
        self.assertEqual(at, sorted(at))
        overview = self.md.split("\n\n")[1]
        self.assertTrue(overview.startswith("Study 'synthetic' (studies/synthetic.toml): 50 "
                                            "specimens of 500, 1000, 4000 clumps"), overview)
        self.assertIn("none failed", overview)
        self.assertIn("Total wall time: 1234.5 s", overview)
        for anchor in ("claims", "figures", "summary", "fits", "limit", "rows", "inputs"):
            self.assertIn(f'<a href="#{anchor}">', self.html)
            self.assertIn(f'<h2 id="{anchor}">', self.html)
            self.assertIn(f"(#{anchor})", self.md)

    def test_inputs_are_a_table_of_dotted_keys(self):
        report = load("study_report")
        rows = report.study_rows({"seeds": [1, 2], "base": {"preparation": {"friction": 0.5},
                                                            "specimen": {"particles": 300}}})
        self.assertEqual(rows, [("seeds", "1, 2"), ("base.preparation.friction", "0.5"),
                                ("base.specimen.particles", "300")])

    def test_reports_show_inputs_fits_and_wall_time(self):
        for report in (self.md, self.html):
            self.assertIn("studies/synthetic.toml", report)
            self.assertIn("Total wall time: 1234.5 s", report)
            self.assertIn("G0 = 20 p0^0.5", report)
            self.assertIn("G0 = 20.4 p0^0.5", report)  # the linear-response fit
            self.assertIn("G0/p0^(1/3) = 18 CN_particle - 40", report)
            self.assertIn("needs at least 2 points, got 1", report)
        self.assertIn("deposition 45°", self.md)

    def test_no_temporary_files_are_left(self):
        self.assertEqual(sorted(os.listdir(self.dir)),
                         ["figures", "report.html", "report.md", "results.json"])
        self.assertEqual(sorted(os.listdir(os.path.join(self.dir, "figures"))),
                         sorted(f"{n}.{ext}" for n in FIGURES for ext in ("png", "svg")))


@unittest.skipUnless(HAVE_MATPLOTLIB, f"{sys.executable} has no matplotlib")
class PartialStudy(unittest.TestCase):
    """Only the pressure series of the linear solver: the rest is skipped with a note."""

    def test_missing_series_are_skipped_and_stale_figures_removed(self):
        results = synthetic_results()
        results["rows"] = [r for r in results["rows"] if r["sweep"] == "p0"]
        with tempfile.TemporaryDirectory() as folder:
            with open(os.path.join(folder, "results.json"), "w", encoding="utf-8") as f:
                json.dump(results, f)
            os.makedirs(os.path.join(folder, "figures"))
            stale = os.path.join(folder, "figures", "g0_vs_e0.png")
            with open(stale, "wb") as f:
                f.write(b"old")
            out = run_script("study_figures.py", folder, "--measurement", "linear")
            # The mobilised friction belongs to the specimens, whatever the measurement.
            written = {"g0_vs_p0", "g0norm_vs_cn_particle", "g0norm_vs_cn_sphere",
                       "nu0_vs_cn_particle", "nu0_vs_g0norm", "mobilised_friction"}
            for name in FIGURES:
                png = os.path.exists(os.path.join(folder, "figures", name + ".png"))
                self.assertEqual(png, name in written, name)
                if name not in written:
                    self.assertIn(f"skipped {name}:", out)
            self.assertFalse(os.path.exists(stale))
            run_script("study_report.py", folder)
            with open(os.path.join(folder, "report.html"), encoding="utf-8") as f:
                self.assertEqual(f.read().count("data:image/png;base64,"), len(written))


def report_of(results):
    """report.md of `results`, written by study_report.py alone (no figures) in a scratch folder."""
    with tempfile.TemporaryDirectory() as folder:
        with open(os.path.join(folder, "results.json"), "w", encoding="utf-8") as f:
            json.dump(results, f)
        run_script("study_report.py", folder)
        with open(os.path.join(folder, "report.md"), encoding="utf-8") as f:
            return f.read()


class WithoutFigures(unittest.TestCase):
    """The report needs no matplotlib and says when the figures are missing."""

    def test_report_notes_missing_figures(self):
        self.assertIn("No figures: run plots/study_figures.py", report_of(synthetic_results()))

    def test_bad_results_give_a_clear_error(self):
        with tempfile.TemporaryDirectory() as folder:
            with open(os.path.join(folder, "results.json"), "w", encoding="utf-8") as f:
                f.write("{\"study\": {}}")
            scripts = ["study_report.py"] + (["study_figures.py"] if HAVE_MATPLOTLIB else [])
            for script in scripts:
                done = subprocess.run([sys.executable, os.path.join(PLOTS, script), folder],
                                      capture_output=True, text=True, timeout=300)
                self.assertNotEqual(done.returncode, 0, script)
                self.assertIn("no \"rows\" list", done.stderr, script)


class Flagged(unittest.TestCase):
    """A crept specimen and a row that is not a small-strain elastic response are listed with
    their reasons, and the overview says how many there are and what was done with them."""

    def report(self, include):
        results = synthetic_results()
        rows = results["rows"]
        rows[0]["not_elastic"] = "negative nu0 (-0.39)"
        rows[1]["crept_per_s"] = 1.7e-5
        results["study"]["include_not_elastic"] = include
        return report_of(results), rows

    def test_flagged_rows_are_listed_with_their_reasons(self):
        md, rows = self.report(False)
        self.assertIn("## Flagged measurements", md)
        self.assertIn("1 still crept after their holds", md)
        self.assertIn("1 rows are not a small-strain elastic response and are left out of the "
                      "fits, summary and claims", md)
        section = md.split("## Flagged measurements")[1].split("\n## ")[0]
        self.assertIn(f"| {rows[0]['specimen']} | {rows[0]['measurement']} |", section)
        self.assertIn("negative nu0 (-0.39)", section)
        self.assertIn("| 1.7e-05 | no |", section)
        self.assertIn("the creep's uncertainty", md)
        self.assertIn("are kept in the fits", self.report(True)[0])

    def test_no_flags_say_so(self):
        self.assertIn("No specimen crept after its holds", report_of(synthetic_results()))


class Reference(unittest.TestCase):
    """Reference points beside g0lab's means over seeds, with their ratio, and the Hardin-Richart
    relation at each pressure condition's mean e0, in the report and on the G0-p0 figure."""

    def results(self):
        results = synthetic_results()
        results["reference"] = [{"series": "p0_series", "value": 500.0, "density": "dense",
                                 "quantity": "G0_MPa", "mean": 400.0, "std": 20.0,
                                 "source": "lab A"}]
        results["study"]["empirical"] = ["hardin-round"]
        results["summary"] = [{"series": "p0_series", "label": "500", "density": "dense",
                               "measurement": "probe", "statistics": {
                                   "G0_MPa": {"mean": 360.0, "sem": 6.0, "n": 3},
                                   "e0": {"mean": 0.55, "sem": 0.01, "n": 3}}}]
        return results

    def test_the_report_gives_the_ratio_to_each_reference_point_and_relation(self):
        md = report_of(self.results())
        section = md.split("## Reference data")[1].split("\n## ")[0]
        self.assertIn("| lab A | p0_series | 500 | dense | G0_MPa | 400 ± 20 | 360 ± 6 (3) | 0.900 |",
                      section)
        # 6908 (2.17 - 0.55)^2 / 1.55 sqrt(500) / 1000 = 261.4 MPa
        predicted = 6908 * (2.17 - 0.55) ** 2 / 1.55 * 500 ** 0.5 / 1000
        self.assertIn(f"| Hardin & Richart 1963, round grains | p0_series | 500 | dense | "
                      f"G0_MPa (probe) | {predicted:.4g} (e = 0.550) | 360 | "
                      f"{360 / predicted:.3f} |", section)
        self.assertIn("No reference data", report_of(synthetic_results()))

    @unittest.skipUnless(HAVE_MATPLOTLIB, f"{sys.executable} has no matplotlib")
    def test_the_g0_p0_figure_draws_the_points_and_the_relation(self):
        figures = load("study_figures")
        study = figures.Study(self.results())
        fig = figures.plot_g0_vs_p0(study)
        labels = [line.get_label() for line in fig.axes[0].get_lines()]
        labels += [c.get_label() for c in fig.axes[0].containers]
        self.assertIn("reference: lab A", labels)
        self.assertTrue(any(label.startswith("Hardin & Richart 1963, round grains, dense (e = ")
                            for label in labels), labels)


def load(name):
    spec = importlib.util.spec_from_file_location(name, os.path.join(PLOTS, name + ".py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@unittest.skipUnless(HAVE_MATPLOTLIB, f"{sys.executable} has no matplotlib")
class Seeds(unittest.TestCase):
    """Realizations of one condition are drawn as their mean with the seed standard deviation,
    the realizations themselves as faint points; the report shows the summary and the claims."""

    def test_means_with_standard_deviations_and_faint_seeds(self):
        figures = load("study_figures")
        rows = []
        for seed, scale in ((1, 0.9), (2, 1.0), (3, 1.1)):
            for ar in (1.0, 2.0):
                r = row("aspect_ratio", "dense", ar=ar, name=f"ar{ar}-s{seed}")
                r["seed"], r["G0_MPa"] = seed, 100.0 * ar * scale
                rows.append(r)
        fig = figures.plot_g0_vs_aspect_ratio(figures.Study({"rows": rows}))
        ax = fig.axes[0]
        bars = [c for c in ax.containers if type(c).__name__ == "ErrorbarContainer"]
        self.assertEqual(len(bars), 1)
        data_line, _, (bar_lines,) = bars[0].lines
        self.assertEqual(list(data_line.get_xdata()), [1.0, 2.0])
        self.assertEqual([round(y, 9) for y in data_line.get_ydata()], [100.0, 200.0])
        # Sample standard deviations of (90, 100, 110) and (180, 200, 220): 10 and 20.
        spans = [seg[1][1] - seg[0][1] for seg in bar_lines.get_segments()]
        self.assertEqual([round(s, 9) for s in spans], [20.0, 40.0])
        faint = [line for line in ax.lines if line.get_alpha() == 0.3]
        self.assertEqual(len(faint), 1)
        self.assertEqual(len(faint[0].get_xdata()), 6)

    def test_report_has_the_summary_and_the_claims(self):
        report = load("study_report")
        results = {"study": {"name": "seeds"}, "rows": [],
                   "summary": [{"series": "shape", "density": "dense", "measurement": "probe",
                                "label": "1.5", "failed": 0,
                                "statistics": {"G0_MPa": {"n": 3, "mean": 150.0, "std": 12.0,
                                                          "sem": 6.9282}}}],
                   "claims": [{"id": "4a", "claim": "dense: G0 levels off",
                               "measure": "d1 against d2", "value": "d1 = 50 ± 8",
                               "verdict": "contradicted", "rule": "the rule"}]}
        md = report.markdown(results, [])
        self.assertIn("## Summary over seeds", md)
        self.assertIn("| shape | dense | probe | 1.5 | 3 | 0 | — | — | — | 150.0 ± 12.0 | — | — | 6.9 |",
                      md)
        self.assertIn("## Claims of the reference study", md)
        self.assertIn("| 4a | dense: G0 levels off | d1 against d2 | d1 = 50 ± 8 | contradicted |",
                      md)


@unittest.skipUnless(HAVE_MATPLOTLIB, f"{sys.executable} has no matplotlib")
class CellTensorFigure(unittest.TestCase):
    """The periodic cell's moduli against the deposition angle: a mean per angle and modulus over
    the seeds, random orientation as a line; no tensor columns, no figure."""

    @staticmethod
    def tensor_rows():
        rows = []
        for angle in (0.0, 90.0, None):
            for seed, e_x in ((1, 1800.0), (2, 1810.0)):
                r = row("deposition_angle", "dense", angle=angle, measurement="linear",
                        orientation="random" if angle is None else "deposition",
                        name=f"a{angle}-s{seed}")
                r["seed"] = seed
                for column in ("E_x_MPa", "E_y_MPa", "E_z_MPa", "G_yz_MPa", "G_xz_MPa",
                               "G_xy_MPa"):
                    r[column] = 700.0
                r["E_x_MPa"] = e_x if angle == 0.0 else 1400.0
                rows.append(r)
        return rows

    def test_each_modulus_is_a_mean_over_seeds_per_angle(self):
        figures = load("study_figures")
        fig = figures.plot_tensor_vs_deposition_angle(figures.Study({"rows": self.tensor_rows()}))
        young, shear = fig.axes
        bars = [c for c in young.containers if type(c).__name__ == "ErrorbarContainer"]
        self.assertEqual(len(bars), 3)
        e_x = next(b for b in bars if b.get_label() == "E_x")
        self.assertEqual(list(e_x.lines[0].get_xdata()), [0.0, 90.0])
        self.assertEqual(list(e_x.lines[0].get_ydata()), [1805.0, 1400.0])
        self.assertIn("E_x, random", [line.get_label() for line in young.lines])
        self.assertEqual(len([c for c in shear.containers
                              if type(c).__name__ == "ErrorbarContainer"]), 3)

    def test_rows_without_a_tensor_are_no_figure(self):
        figures = load("study_figures")
        rows = self.tensor_rows()
        for r in rows:
            del r["E_x_MPa"]
        with self.assertRaises(figures.Skip):
            figures.plot_tensor_vs_deposition_angle(figures.Study({"rows": rows}))


class CellTensorTable(unittest.TestCase):
    """The report's table of the periodic cells' tensors: a row per linear condition with a
    tensor, none without."""

    def test_a_row_per_linear_condition_with_a_tensor(self):
        report = load("study_report")
        stats = {f"{q}_MPa": {"n": 2, "mean": 670.0, "std": 5.0, "sem": 3.5}
                 for q in ("E_x", "E_y", "E_z", "G_yz", "G_xz", "G_xy", "G_yz_coulomb",
                           "G_xz_coulomb", "G_xy_coulomb")}
        stats["zener_ratio"] = {"n": 2, "mean": 0.997, "std": 0.001, "sem": 0.0007}
        stats["affine_shear_ratio"] = {"n": 2, "mean": 1.12, "std": 0.01, "sem": 0.007}
        results = {"summary": [
            {"series": "dep", "density": "dense", "measurement": "linear", "label": "30",
             "statistics": stats},
            {"series": "dep", "density": "dense", "measurement": "probe", "label": "30",
             "statistics": stats},
            {"series": "walls", "density": "dense", "measurement": "linear", "label": "all",
             "statistics": {"G0_MPa": {"n": 3, "mean": 600.0}}}]}
        table = report.tensor_rows(results)
        self.assertEqual(len(table), 1)
        self.assertEqual(table[0][:5], ["dep", "dense", "30", 2, "670.0 ± 5.0"])
        self.assertEqual(table[0][10], "0.997 ± 0.001")
        self.assertEqual(report.tensor_rows({"summary": results["summary"][2:]}), [])


@unittest.skipUnless(HAVE_MATPLOTLIB, f"{sys.executable} has no matplotlib")
class SpecimenSize(unittest.TestCase):
    """A particles sweep split over two series: one figure of every quantity against N with the
    ratios to the largest N, and a report table of the means with their ratios."""

    @staticmethod
    def size_rows():
        rows = []
        for series, n, g0 in (("size", 500, 240.0), ("size", 2000, 285.0),
                              ("size-4000", 4000, 300.0)):
            for seed, scale in ((1, 0.98), (2, 1.0), (3, 1.02)):
                r = row("particles", "dense", particles=n, series=series,
                        name=f"n{n}-s{seed}")
                r["seed"], r["G0_MPa"] = seed, g0 * scale
                rows.append(r)
        return rows

    def test_the_figure_draws_each_quantity_and_the_ratios(self):
        figures = load("study_figures")
        fig = figures.plot_size_effect(figures.Study({"rows": self.size_rows()}))
        self.assertEqual(len(fig.axes), 6)
        g0_axes = fig.axes[3]
        bars = [c for c in g0_axes.containers if type(c).__name__ == "ErrorbarContainer"]
        self.assertEqual(len(bars), 1)
        self.assertEqual(list(bars[0].lines[0].get_xdata()), [500.0, 2000.0, 4000.0])
        self.assertEqual([round(y, 9) for y in bars[0].lines[0].get_ydata()],
                         [240.0, 285.0, 300.0])
        ratio = next(line for line in fig.axes[5].lines if line.get_label() == "dense: G0")
        self.assertEqual([round(y, 9) for y in ratio.get_ydata()], [0.8, 0.95, 1.0])

    def test_one_size_is_not_a_figure(self):
        figures = load("study_figures")
        rows = [r for r in self.size_rows() if r["particles"] == 4000]
        with self.assertRaises(figures.Skip):
            figures.plot_size_effect(figures.Study({"rows": rows}))

    def test_the_wall_layer_fit_recovers_a_bulk_value_and_its_slope(self):
        report = load("study_report")
        rows = []
        for n in (500, 1000, 2000, 4000):
            for seed in (1, 2):
                r = row("particles", "dense", particles=n, name=f"n{n}-s{seed}")
                # e0 = 0.4 + 1.0 N^(-1/3) exactly, seeds alike: the fit must return both.
                r["seed"], r["e0"] = seed, 0.4 + 1.0 * n ** (-1 / 3)
                rows.append(r)
        table = report.wall_layer_rows({"rows": rows})
        e0 = next(t for t in table if t[1] == "e0")
        self.assertEqual(e0[2], "0.4000 ± 0.0000")
        self.assertTrue(e0[3].startswith("1 ± "), e0[3])  # the error: rounding only
        self.assertLess(float(e0[3].split("± ")[1]), 1e-12)
        self.assertEqual(e0[4], "1.000")
        self.assertEqual(e0[5], 8)
        # At N = 1000, 0.4 + 0.1 over 0.4.
        self.assertIn("1000: 1.250", e0[6])
        self.assertEqual(report.wall_layer_rows({"rows": rows[:4]}), [])  # two sizes: no fit

    def test_the_report_gives_means_and_ratios_to_the_largest_size(self):
        report = load("study_report")
        def condition(series, n, mean, sem):
            return {"series": series, "sweep": "particles", "density": "dense",
                    "measurement": "probe", "value": n, "label": f"{n}",
                    "statistics": {"G0_MPa": {"n": 3, "mean": mean, "std": sem * 3 ** 0.5,
                                              "sem": sem}}}
        results = {"study": {"name": "size"}, "rows": [],
                   "summary": [condition("size", 500, 240.0, 3.0),
                               condition("size-4000", 4000, 300.0, 4.0)]}
        table = report.size_rows(results)
        self.assertEqual([r[:4] for r in table], [["dense", "probe", "500", 3],
                                                  ["dense", "probe", "4000", 3]])
        # 240/300 = 0.8 with 0.8 sqrt((3/240)^2 + (4/300)^2) = 0.0146.
        self.assertEqual(table[0][7], "240.0 ± 3.0 (0.800 ± 0.015)")
        self.assertEqual(table[1][7], "300.0 ± 4.0")
        md = report.markdown(results, [])
        self.assertIn("## Specimen size", md)
        self.assertNotIn("## Specimen size", report.markdown({"rows": [], "summary": []}, []))


if __name__ == "__main__":
    unittest.main()
