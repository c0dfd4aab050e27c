"""Opens a study's report.html in Debian's headless Chromium and checks what a reader sees.

    /usr/bin/python3 tests/plots/report_in_browser.py RESULTS_DIR/report.html [--figures N]

Checks, on a 1280 x 800 laptop screen: every image has loaded (a natural width above zero), and
there are N of them if --figures is given; every internal link (href="#...") names an element of
the page; the browser reported no error (no script exception, no console or network error); the
claims table starts on the first screen with its first claim visible; the page is no wider than
the screen (wide tables scroll in their own box). Prints one line per failed check and exits 1
if any failed, 2 if no browser could be started.

The browser is driven through the DevTools protocol on a pipe (--remote-debugging-pipe: JSON
messages ending in a NUL byte, read on fd 3 and written on fd 4), so the page is checked as it is,
with nothing injected into it.
"""

import argparse
import fcntl
import json
import os
import pathlib
import select
import shutil
import subprocess
import sys
import tempfile
import time

BROWSERS = ("chromium-headless-shell", "chromium", "chromium-browser")
SCREEN = {"width": 1280, "height": 800}

# What the page shows, measured in the page once it has loaded.
PAGE_FACTS = """(() => {
  const images = [...document.images].map((img, k) => ({
    index: k, loaded: img.complete && img.naturalWidth > 0,
    caption: (img.closest('figure')?.querySelector('figcaption')?.textContent || img.alt || '')
               .slice(0, 80)}));
  const links = [...document.querySelectorAll('a[href^="#"]')].map(a => {
    const target = decodeURIComponent(a.getAttribute('href').slice(1));
    return {target, text: a.textContent.slice(0, 60),
            resolves: target !== '' && (document.getElementById(target) !== null ||
                                        document.getElementsByName(target).length > 0)};
  });
  const heading = [...document.querySelectorAll('h2')]
                    .find(h => h.textContent.startsWith('Claims of the reference study'));
  let claims = null;
  if (heading) {
    let node = heading.nextElementSibling;
    while (node && node.tagName !== 'H2' && !(node.tagName === 'TABLE' || node.querySelector?.('table')))
      node = node.nextElementSibling;
    const table = node && node.tagName !== 'H2' ? (node.tagName === 'TABLE' ? node : node.querySelector('table')) : null;
    if (table) {
      const rows = table.rows;
      claims = {top: table.getBoundingClientRect().top, rows: rows.length,
                first_claim_bottom: rows.length > 1 ? rows[1].getBoundingClientRect().bottom : null};
    }
  }
  return {images, links, claims, has_claims_heading: !!heading,
          page_width: document.documentElement.scrollWidth, screen_width: window.innerWidth,
          screen_height: window.innerHeight};
})()"""


class Browser:
    """A headless Chromium and its DevTools pipe."""

    def __init__(self, executable):
        self.profile = tempfile.mkdtemp(prefix="g0lab-browser-")
        to_browser_r, self.to_browser = os.pipe()
        self.from_browser, from_browser_w = os.pipe()
        # The browser reads commands on its fd 3 and writes answers and events on its fd 4.
        def wire():  # in the child: move both ends out of the way first, then onto 3 and 4
            commands, answers = (fcntl.fcntl(fd, fcntl.F_DUPFD, 10)
                                 for fd in (to_browser_r, from_browser_w))
            os.dup2(commands, 3)
            os.dup2(answers, 4)
        args = [executable, "--headless", "--remote-debugging-pipe", "--disable-gpu",
                "--no-first-run", "--no-default-browser-check", "--disable-extensions",
                f"--user-data-dir={self.profile}",
                f"--window-size={SCREEN['width']},{SCREEN['height']}", "about:blank"]
        if os.geteuid() == 0:
            args.insert(1, "--no-sandbox")  # Chromium's sandbox refuses to run as root
        self.process = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                        stderr=subprocess.DEVNULL, preexec_fn=wire,
                                        close_fds=False)
        os.close(to_browser_r)
        os.close(from_browser_w)
        self.buffer = b""
        self.next_id = 0
        self.events = []

    def close(self):
        try:  # a browser asked to close has finished writing its profile when it exits
            self.send("Browser.close", timeout=10)
        except (OSError, RuntimeError, TimeoutError):
            pass
        os.close(self.to_browser)
        os.close(self.from_browser)
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        shutil.rmtree(self.profile, ignore_errors=True)

    def _read_message(self, deadline):
        while b"\0" not in self.buffer:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([self.from_browser], [], [], left)[0]:
                raise TimeoutError("the browser did not answer in time")
            chunk = os.read(self.from_browser, 1 << 20)
            if not chunk:
                raise RuntimeError("the browser closed its DevTools pipe")
            self.buffer += chunk
        message, self.buffer = self.buffer.split(b"\0", 1)
        return json.loads(message)

    def send(self, method, params=None, session=None, timeout=30.0):
        """Sends a command and returns its result; events that arrive meanwhile are kept."""
        self.next_id += 1
        message = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self.to_browser, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            answer = self._read_message(deadline)
            if answer.get("id") == self.next_id:
                if "error" in answer:
                    raise RuntimeError(f"{method}: {answer['error'].get('message')}")
                return answer.get("result", {})
            self.events.append(answer)

    def collect_events(self, seconds):
        """Keeps every event that arrives within `seconds`."""
        deadline = time.monotonic() + seconds
        try:
            while True:
                self.events.append(self._read_message(deadline))
        except TimeoutError:
            pass

    def wait_for(self, method, timeout=60.0):
        for k, event in enumerate(self.events):
            if event.get("method") == method:
                return self.events.pop(k)
        deadline = time.monotonic() + timeout
        while True:
            event = self._read_message(deadline)
            if event.get("method") == method:
                return event
            self.events.append(event)


def find_browser():
    for name in BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    return None


def browser_errors(events):
    """The page's script exceptions and its console and network errors, one line each."""
    errors = []
    for event in events:
        method, params = event.get("method"), event.get("params", {})
        if method == "Runtime.exceptionThrown":
            details = params.get("exceptionDetails", {})
            text = details.get("exception", {}).get("description") or details.get("text")
            errors.append(f"script exception: {text}")
        elif method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
            text = " ".join(str(a.get("value", a.get("description", ""))) for a in
                            params.get("args", []))
            errors.append(f"console {params['type']}: {text}")
        elif method == "Log.entryAdded" and params.get("entry", {}).get("level") == "error":
            entry = params["entry"]
            errors.append(f"{entry.get('source', 'browser')} error: {entry.get('text')}")
    return errors


def inspect(report, browser):
    """Loads the report in a new tab and returns what the page shows and what the browser
    reported about it."""
    target = browser.send("Target.createTarget", {"url": "about:blank"})["targetId"]
    session = browser.send("Target.attachToTarget", {"targetId": target, "flatten": True})[
        "sessionId"]
    try:
        for domain in ("Page", "Runtime", "Log"):
            browser.send(f"{domain}.enable", session=session)
        browser.send("Emulation.setDeviceMetricsOverride",
                     {**SCREEN, "deviceScaleFactor": 1, "mobile": False}, session=session)
        browser.events.clear()  # what about:blank and earlier tabs said is not the report's
        browser.send("Page.navigate", {"url": pathlib.Path(report).resolve().as_uri()},
                     session=session)
        browser.wait_for("Page.loadEventFired")
        facts = browser.send("Runtime.evaluate", {"expression": PAGE_FACTS,
                                                  "returnByValue": True}, session=session)
        if "exceptionDetails" in facts:
            raise RuntimeError(f"measuring the page failed: {facts['exceptionDetails']}")
        # Late console messages (a failing image decodes after the load event) get a moment.
        browser.collect_events(0.5)
        return facts["result"]["value"], browser_errors(
            e for e in browser.events if e.get("sessionId") == session)
    finally:
        browser.send("Target.closeTarget", {"targetId": target})


def failures(page, errors, figures=None):
    """One line per failed check of what the page shows."""
    out = [f"image {img['index']} did not load ({img['caption']!r})"
           for img in page["images"] if not img["loaded"]]
    if figures is not None and len(page["images"]) != figures:
        out.append(f"{len(page['images'])} images on the page, expected {figures}")
    out += [f"link {link['text']!r} points to #{link['target']}, which is not on the page"
            for link in page["links"] if not link["resolves"]]
    out += errors
    claims = page["claims"]
    if not page["has_claims_heading"]:
        out.append("no 'Claims of the reference study' section")
    elif claims is None:
        out.append("the claims section has no table")
    elif claims["top"] >= page["screen_height"]:
        out.append(f"the claims table starts at {claims['top']:.0f} px, below the first screen "
                   f"({page['screen_height']} px)")
    elif claims["first_claim_bottom"] is not None and \
            claims["first_claim_bottom"] > page["screen_height"]:
        out.append(f"the first claim ends at {claims['first_claim_bottom']:.0f} px, below the "
                   f"first screen ({page['screen_height']} px)")
    if page["page_width"] > page["screen_width"]:
        out.append(f"the page is {page['page_width']} px wide on a {page['screen_width']} px "
                   "screen (a table or figure does not fit and does not scroll in its own box)")
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("report", help="a study's report.html")
    parser.add_argument("--figures", type=int, help="the number of figures it must show")
    args = parser.parse_args()
    executable = find_browser()
    if executable is None:
        print("no headless Chromium found (Debian: apt-get install chromium-headless-shell)",
              file=sys.stderr)
        return 2
    browser = Browser(executable)
    try:
        page, errors = inspect(args.report, browser)
    finally:
        browser.close()
    problems = failures(page, errors, args.figures)
    for line in problems:
        print(line)
    if not problems:
        print(f"{args.report}: {len(page['images'])} images loaded, {len(page['links'])} "
              f"internal links resolve, no browser errors, claims table at "
              f"{page['claims']['top']:.0f} px of {page['screen_height']}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
