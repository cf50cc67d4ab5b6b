#!/usr/bin/env python3
"""Check hauv's report.html in headless Chromium at several window widths (issue 11).

Usage:
    python3 scripts/check_report.py --screenshots DIR [--install] [--widths 1400,800] REPORT.html...

For each report and width it starts nothing new: one `chromedriver` (the Debian package
`chromium-driver`) drives one headless Chromium over the W3C WebDriver HTTP API (urllib only), sets
the viewport width, opens every <details> block and asserts, by JavaScript run in the page:

  * the page is not wider than the window: document.documentElement.scrollWidth <= innerWidth;
  * every table, <pre>, figure and heading ends inside the viewport, or sits in a box that scrolls
    horizontally (overflow-x auto/scroll) and itself ends inside the viewport;
  * the requirement table (#requirements-table) is there, every checked quantity (tr.check) has one
    verdict cell reading PASS or FAIL whose class says the same, PASS and FAIL cells are coloured
    (green and red backgrounds), and every failing requirement marks exactly one decisive value.

Screenshots (PNG, viewport-sized) of the top of the page and of each section are written to DIR as
<report-dir-name>-<width>-<section>.png. With --install, missing chromium/chromedriver are installed
with apt-get. Exit status: 0 all checks pass, 1 a check failed, 2 setup error. The chromedriver
started here (and the browser it started) is stopped on exit.
"""

import argparse
import base64
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
from pathlib import Path

CHROMIUM_CANDIDATES = ["chromium", "chromium-browser", "google-chrome"]
WINDOW_HEIGHT = 1000

CHECK_JS = r"""
const out = {failures: [], info: {}};
document.querySelectorAll('details').forEach(d => { d.open = true; });
const vw = window.innerWidth;
out.info.innerWidth = vw;
out.info.scrollWidth = document.documentElement.scrollWidth;
if (document.documentElement.scrollWidth > vw) {
  out.failures.push(`page scrollWidth ${document.documentElement.scrollWidth} > innerWidth ${vw}`);
}
function scroller(el) {
  for (let p = el.parentElement; p && p !== document.body; p = p.parentElement) {
    const ox = getComputedStyle(p).overflowX;
    if (ox === 'auto' || ox === 'scroll') return p;
  }
  return null;
}
function label(el) {
  return el.tagName.toLowerCase() + (el.id ? '#' + el.id : '') +
    (el.className && typeof el.className === 'string' ? '.' + el.className.split(' ').join('.') : '');
}
let scrolling = [];
for (const el of document.querySelectorAll('table, pre, figure, h1, h2, h3, p, nav, details')) {
  const r = el.getBoundingClientRect();
  if (r.right <= vw + 0.5) continue;
  const s = scroller(el);
  if (s && s.getBoundingClientRect().right <= vw + 0.5) { scrolling.push(label(el)); continue; }
  out.failures.push(`${label(el)} ends at ${r.right.toFixed(0)} px, beyond the ${vw} px viewport, outside a scroll box`);
}
out.info.tables_scrolling_in_their_box = scrolling;
const rt = document.getElementById('requirements-table');
if (!rt) {
  out.failures.push('no #requirements-table');
} else {
  const rows = rt.querySelectorAll('tr.check');
  if (rows.length === 0) out.failures.push('requirement table has no tr.check row');
  let pass = 0, fail = 0;
  for (const tr of rows) {
    const v = tr.querySelectorAll('td.verdict');
    if (v.length !== 1) { out.failures.push(`row "${tr.cells[0].innerText.replace(/\s+/g, " ")}" has ${v.length} verdict cells`); continue; }
    const text = v[0].textContent.trim();
    const cls = v[0].classList.contains('pass') ? 'PASS' : v[0].classList.contains('fail') ? 'FAIL' : '?';
    if (text !== cls) out.failures.push(`row "${tr.cells[0].innerText.replace(/\s+/g, " ")}": verdict text ${text}, class ${cls}`);
    const rgb = getComputedStyle(v[0]).backgroundColor.match(/\d+/g).map(Number);
    if (text === 'PASS') { pass++; if (!(rgb[1] > rgb[0])) out.failures.push(`PASS cell not green: ${rgb}`); }
    if (text === 'FAIL') { fail++; if (!(rgb[0] > rgb[1])) out.failures.push(`FAIL cell not red: ${rgb}`); }
  }
  out.info.pass_cells = pass;
  out.info.fail_cells = fail;
  for (const tb of rt.tBodies) {
    const head = tb.querySelector('tr.req-head');
    const failing = head && head.classList.contains('fail');
    const marked = tb.querySelectorAll('tr.decisive mark.decisive').length;
    if (failing && marked !== 1) out.failures.push(`failing requirement ${tb.id} marks ${marked} decisive values`);
    if (!failing && marked !== 0) out.failures.push(`passing requirement ${tb.id} marks a decisive value`);
  }
  const r = rt.getBoundingClientRect();
  out.info.requirement_table_fits = r.right <= vw + 0.5;
}
out.info.sections = Array.from(document.querySelectorAll('h2[id], table#thrusters, table#connections, table#events'))
  .map(h => h.id);
return out;
"""


class Driver:
    """A chromedriver process and one browser session, spoken to over HTTP."""

    def __init__(self, chromedriver, chromium):
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            self.port = s.getsockname()[1]
        # the browser's profile and scratch files go into a folder of our own, removed on close
        self.scratch = tempfile.mkdtemp(prefix="hauv-check-report-")
        env = dict(os.environ, TMPDIR=self.scratch)
        # own process group: the browser it starts can be stopped with it
        self.proc = subprocess.Popen(
            [chromedriver, f"--port={self.port}"],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
            env=env,
        )
        self.base = f"http://127.0.0.1:{self.port}"
        self.session = None
        deadline = time.time() + 20
        while True:
            try:
                if self._call("GET", "/status").get("ready"):
                    break
            except (urllib.error.URLError, ConnectionError):
                pass
            if time.time() > deadline or self.proc.poll() is not None:
                raise RuntimeError("chromedriver did not become ready")
            time.sleep(0.2)
        caps = {
            "capabilities": {
                "alwaysMatch": {
                    "browserName": "chrome",
                    "goog:chromeOptions": {
                        "binary": chromium,
                        "args": [
                            "--headless=new",
                            "--no-sandbox",
                            "--disable-gpu",
                            "--disable-dev-shm-usage",
                            f"--user-data-dir={os.path.join(self.scratch, 'profile')}",
                        ],
                    },
                }
            }
        }
        self.session = self._call("POST", "/session", caps)["sessionId"]

    def _call(self, method, path, body=None):
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(self.base + path, data=data, method=method)
        req.add_header("Content-Type", "application/json")
        with urllib.request.urlopen(req, timeout=120) as r:
            reply = json.loads(r.read().decode() or "{}")
        return reply.get("value", reply)

    def cmd(self, method, path, body=None):
        return self._call(method, f"/session/{self.session}{path}", body)

    def set_viewport_width(self, width):
        """Resize the window until the page's innerWidth is `width` (the window adds its frame)."""
        outer = width
        for _ in range(4):
            self.cmd("POST", "/window/rect", {"width": outer, "height": WINDOW_HEIGHT})
            inner = self.run_js("return window.innerWidth;")
            if inner == width:
                return
            outer += width - inner
        raise RuntimeError(f"could not set the viewport to {width} px (innerWidth {inner})")

    def run_js(self, script):
        return self.cmd("POST", "/execute/sync", {"script": script, "args": []})

    def screenshot(self, path):
        path.write_bytes(base64.b64decode(self.cmd("GET", "/screenshot")))

    def close(self):
        try:
            if self.session:
                self.cmd("DELETE", "")
        except (urllib.error.URLError, ConnectionError, OSError):
            pass
        finally:
            if self.proc.poll() is None:
                try:
                    os.killpg(self.proc.pid, signal.SIGTERM)
                    self.proc.wait(timeout=10)
                except (ProcessLookupError, subprocess.TimeoutExpired):
                    try:
                        os.killpg(self.proc.pid, signal.SIGKILL)
                    except ProcessLookupError:
                        pass
                    self.proc.wait()
            shutil.rmtree(self.scratch, ignore_errors=True)


def find_tools(install):
    chromium = next((shutil.which(c) for c in CHROMIUM_CANDIDATES if shutil.which(c)), None)
    driver = shutil.which("chromedriver")
    if (chromium is None or driver is None) and install:
        print("installing chromium and chromium-driver with apt-get", file=sys.stderr)
        subprocess.run(["apt-get", "update"], check=True, stdout=subprocess.DEVNULL)
        subprocess.run(["apt-get", "install", "-y", "chromium", "chromium-driver"], check=True, stdout=subprocess.DEVNULL)
        return find_tools(False)
    if chromium is None or driver is None:
        raise RuntimeError("chromium and chromedriver are needed: apt-get install -y chromium chromium-driver (or --install)")
    return driver, chromium


def check(driver, report, width, shots):
    """Check `report` at `width`; save screenshots; return the list of failures."""
    driver.set_viewport_width(width)
    driver.cmd("POST", "/url", {"url": report.resolve().as_uri()})
    result = driver.run_js(CHECK_JS)
    stem = report.parent.name or report.stem
    driver.run_js("window.scrollTo(0, 0);")
    driver.screenshot(shots / f"{stem}-{width}-top.png")
    for section in result["info"]["sections"]:
        # a table: show the heading above it too
        driver.run_js(
            f"const el = document.getElementById({json.dumps(section)});"
            "const h = el.tagName === 'TABLE' ? el.parentElement.previousElementSibling : el;"
            "(h || el).scrollIntoView();"
        )
        driver.screenshot(shots / f"{stem}-{width}-{section}.png")
    info = result["info"]
    print(
        f"{report} @ {width} px: scrollWidth {info['scrollWidth']} / innerWidth {info['innerWidth']}, "
        f"{info.get('pass_cells', 0)} PASS and {info.get('fail_cells', 0)} FAIL cells, requirement table "
        f"{'fits' if info.get('requirement_table_fits') else 'scrolls in its box'}, "
        f"scrolling in their box: {', '.join(info['tables_scrolling_in_their_box']) or 'none'}: "
        f"{'ok' if not result['failures'] else 'FAILED'}"
    )
    return [f"{report} @ {width} px: {f}" for f in result["failures"]]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("reports", nargs="+", type=Path, help="report.html files")
    ap.add_argument("--screenshots", required=True, type=Path, help="folder for the PNG screenshots")
    ap.add_argument("--widths", default="1400,800", help="viewport widths in px, comma-separated (default 1400,800)")
    ap.add_argument("--install", action="store_true", help="apt-get install chromium chromium-driver if missing")
    args = ap.parse_args()
    try:
        widths = [int(w) for w in args.widths.split(",")]
        for r in args.reports:
            if not r.is_file():
                raise RuntimeError(f"{r}: no such file")
        args.screenshots.mkdir(parents=True, exist_ok=True)
        chromedriver, chromium = find_tools(args.install)
        driver = Driver(chromedriver, chromium)
    except (RuntimeError, ValueError, OSError, subprocess.CalledProcessError) as e:
        print(f"check_report: {e}", file=sys.stderr)
        return 2
    failures = []
    try:
        for r in args.reports:
            for w in widths:
                failures += check(driver, r, w, args.screenshots)
    except (RuntimeError, urllib.error.URLError, KeyError) as e:
        print(f"check_report: {e}", file=sys.stderr)
        return 2
    finally:
        driver.close()
    for f in failures:
        print(f"FAIL {f}", file=sys.stderr)
    print(f"{len(args.reports)} report(s) x {len(widths)} width(s): {len(failures)} failure(s); screenshots in {args.screenshots}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
