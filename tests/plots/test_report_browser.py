"""report.html in a real browser (Debian's headless Chromium, tests/plots/report_in_browser.py):
a full synthetic study passes every check, and each kind of defect is caught.

The test command installs chromium-headless-shell and sets G0LAB_REQUIRE_BROWSER=1, so there a
missing browser fails the test instead of skipping it.
"""

import importlib.util
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import report_in_browser  # noqa: E402
import test_plots  # noqa: E402

BROWSER = report_in_browser.find_browser()
REQUIRED = os.environ.get("G0LAB_REQUIRE_BROWSER") == "1"
HAVE_MATPLOTLIB = importlib.util.find_spec("matplotlib") is not None


def claims(count):
    """Claims as long as study/claims writes them."""
    return [{"id": str(k + 1), "claim": f"finding {k + 1}: G0 = A p0^n holds for dense and loose",
             "measure": "power-law fit of G0 against p0 over the pressure series, every "
                        "realization: A, n and R^2 (log space) per density",
             "value": "dense: A = 60.64 ± 1.7, n = 0.3711 ± 0.0045, R^2 = 0.998 (15 points)",
             "verdict": "supported",
             "rule": "supported when R^2 >= 0.95 and n > 0 for both densities, contradicted "
                     "when R^2 < 0.8 for either"} for k in range(count)]


def check(report, browser):
    page, errors = report_in_browser.inspect(report, browser)
    return page, report_in_browser.failures(page, errors, len(test_plots.FIGURES))


@unittest.skipUnless(HAVE_MATPLOTLIB, f"{sys.executable} has no matplotlib")
@unittest.skipUnless(BROWSER or REQUIRED, "no headless Chromium (chromium-headless-shell)")
class ReportInBrowser(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        if BROWSER is None:
            raise AssertionError("G0LAB_REQUIRE_BROWSER=1 but no headless Chromium is installed "
                                 "(apt-get install chromium-headless-shell)")
        cls.browser = report_in_browser.Browser(BROWSER)  # one browser, a tab per check
        cls.tmp = tempfile.TemporaryDirectory()
        cls.dir = cls.tmp.name
        results = test_plots.synthetic_results()
        results["claims"] = claims(11)
        with open(os.path.join(cls.dir, "results.json"), "w", encoding="utf-8") as f:
            json.dump(results, f)
        test_plots.run_script("study_figures.py", cls.dir)
        test_plots.run_script("study_report.py", cls.dir)
        cls.report = os.path.join(cls.dir, "report.html")
        with open(cls.report, encoding="utf-8") as f:
            cls.html = f.read()

    @classmethod
    def tearDownClass(cls):
        cls.browser.close()
        cls.tmp.cleanup()

    def broken(self, name, old, new):
        """A copy of the report with one defect."""
        self.assertIn(old, self.html)
        path = os.path.join(self.dir, name)
        with open(path, "w", encoding="utf-8") as f:
            f.write(self.html.replace(old, new, 1))
        return path

    def test_the_report_passes_every_check(self):
        page, problems = check(self.report, self.browser)
        self.assertEqual(problems, [])
        self.assertEqual(len(page["images"]), len(test_plots.FIGURES))
        self.assertGreaterEqual(len(page["links"]), 9)  # the contents
        self.assertEqual(page["claims"]["rows"], 12)  # the header and 11 claims
        self.assertLess(page["claims"]["first_claim_bottom"], page["screen_height"])
        self.assertLessEqual(page["page_width"], page["screen_width"])

    def test_a_figure_that_does_not_load_is_caught(self):
        page, problems = check(self.broken("image.html", 'src="data:image/png;base64,',
                                           'src="data:image/png;base64,AAAA'), self.browser)
        self.assertEqual(sum(not img["loaded"] for img in page["images"]), 1)
        self.assertIn("image 0 did not load", "\n".join(problems))

    def test_a_dangling_link_is_caught(self):
        _, problems = check(self.broken("link.html", 'href="#figures"', 'href="#figure"'), self.browser)
        self.assertIn("points to #figure, which is not on the page", "\n".join(problems))

    def test_a_script_error_and_a_console_error_are_caught(self):
        _, problems = check(self.broken(
            "script.html", "</body>",
            "<script>console.error('from the page'); undefined_name();</script></body>"),
            self.browser)
        text = "\n".join(problems)
        self.assertIn("console error: from the page", text)
        self.assertIn("script exception: ReferenceError: undefined_name is not defined", text)

    def test_claims_below_the_first_screen_are_caught(self):
        _, problems = check(self.broken("claims.html", "<h2 id=\"claims\">",
                                        "<div style=\"height: 2000px\"></div><h2 id=\"claims\">"),
                            self.browser)
        self.assertIn("below the first screen", "\n".join(problems))

    def test_a_page_wider_than_the_screen_is_caught(self):
        _, problems = check(self.broken("wide.html", "<h2 id=\"claims\">",
                                        "<div style=\"width: 3000px\">wide</div><h2 id=\"claims\">"),
                            self.browser)
        self.assertIn("px wide on a 1280 px screen", "\n".join(problems))

    def test_the_command_line_exits_1_on_a_defect_and_0_on_the_report(self):
        script = os.path.join(HERE, "report_in_browser.py")
        good = subprocess.run([sys.executable, script, self.report, "--figures",
                               str(len(test_plots.FIGURES))], capture_output=True, text=True,
                              timeout=120)
        self.assertEqual(good.returncode, 0, good.stdout + good.stderr)
        self.assertIn(f"{len(test_plots.FIGURES)} images loaded", good.stdout)
        bad = subprocess.run([sys.executable, script, self.report, "--figures", "99"],
                             capture_output=True, text=True, timeout=120)
        self.assertEqual(bad.returncode, 1)
        self.assertIn("expected 99", bad.stdout)


if __name__ == "__main__":
    unittest.main()
