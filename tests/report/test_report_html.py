#!/usr/bin/python3
"""report.html in a real browser: Debian's chromium, headless, its DOM dumped after the
page's script ran (--virtual-time-budget). With #selftest the page clicks its own headers,
types in its filter and loads its figures, and writes what it saw into <pre id=selftest>.

Checks: no console message (an uncaught error, a blocked load); one table row per run;
sorting by run and by a metric orders the rows; the filter shows the rows holding its text
and none for text no row holds; every figure has a non-zero natural size; text from a run's
files is shown as text, never run as HTML; 1,000 runs: page build and sort times printed.

usage: test_report_html.py COLEARN_BINARY   (exit 77: chromium is not installed)
"""
import html.parser
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import time
import zlib

COLEARN = sys.argv[1]
BROWSER = shutil.which("chromium") or shutil.which("chromium-browser")
if not BROWSER:
    print("SKIP: chromium is not installed (scripts/install-deps.sh installs Debian's chromium)")
    sys.exit(77)

INJECTION = "<script>document.title='pwned'</script><img src=x onerror=\"document.title='pwned'\">"
failures = []


def check(condition, what):
    print(("ok    " if condition else "FAIL  ") + what)
    if not condition:
        failures.append(what)


def png(width, height):
    """A valid grey PNG of that size."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    rows = b"".join(b"\x00" + b"\x80" * width for _ in range(height))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))


def write_run(folder, name, accuracy, violated=False, message="", figures=False, status="completed"):
    run = os.path.join(folder, name)
    os.makedirs(os.path.join(run, "plots"))
    checked = 100
    summary = {"status": status, "message": message, "experiment": {"name": "gen"},
               "final": {"epoch": 3, "test_acc_output": accuracy}, "best": {"test_acc_output": accuracy},
               "headline": ["test_acc_output"], "warnings": [],
               "convergence": {"margin": {"min": -0.5 if violated else 0.25, "violating_steps": 7 if violated else 0,
                                          "steps_checked": checked, "held": not violated}}}
    with open(os.path.join(run, "summary.json"), "w") as f:
        json.dump(summary, f)
    with open(os.path.join(run, "config.yaml"), "w") as f:
        f.write(f"name: gen\nseed: {len(name)}\nlearner:\n  params:\n    learning_rate: {accuracy}\n")
    with open(os.path.join(run, "run.log"), "w") as f:
        f.write("log\n")
    if figures:
        with open(os.path.join(run, "plots", "accuracy.png"), "wb") as f:
            f.write(png(32, 20))
        with open(os.path.join(run, "plots", "accuracy.svg"), "w") as f:
            f.write('<svg xmlns="http://www.w3.org/2000/svg" width="32" height="20"><path d="M0 0L32 20"/></svg>')
        with open(os.path.join(run, "plots", "margin.svg"), "w") as f:
            f.write('<svg xmlns="http://www.w3.org/2000/svg" width="40" height="10"><path d="M0 0L40 10"/></svg>')


def colearn_html(folder):
    started = time.monotonic()
    r = subprocess.run([COLEARN, "report", "--html", folder], capture_output=True, text=True)
    seconds = time.monotonic() - started
    if r.returncode != 0:
        print(r.stdout, r.stderr)
    check(r.returncode == 0 and r.stdout.strip().endswith("report.html"), "colearn report --html prints the page's path")
    return os.path.join(folder, "report.html"), seconds


def chromium(page, fragment=""):
    """The DOM after the page's script ran, and chromium's console lines."""
    started = time.monotonic()
    with tempfile.TemporaryDirectory() as profile:
        r = subprocess.run([BROWSER, "--headless=new", "--disable-gpu", "--no-sandbox", "--no-first-run",
                            f"--user-data-dir={profile}", "--enable-logging=stderr", "--v=0",
                            "--virtual-time-budget=20000", "--dump-dom", "file://" + page + fragment],
                           capture_output=True, text=True, timeout=180)
    console = [line for line in r.stderr.splitlines() if "CONSOLE" in line or "Uncaught" in line]
    return r.stdout, console, time.monotonic() - started


class RunsTable(html.parser.HTMLParser):
    """The rows of <table id=runs> and the text of <pre id=selftest> in a DOM."""
    def __init__(self, text):
        super().__init__()
        self.rows, self.selftest, self.scripts = [], "", 0
        self._in_runs = self._in_body = self._in_selftest = False
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "table":
            self._in_runs = a.get("id") == "runs"
        elif tag == "tbody" and self._in_runs:
            self._in_body = True
        elif tag == "tr" and self._in_body:
            self.rows.append(a.get("title", ""))
        elif tag == "pre" and a.get("id") == "selftest":
            self._in_selftest = True
        elif tag == "script":
            self.scripts += 1

    def handle_endtag(self, tag):
        if tag == "table":
            self._in_runs = self._in_body = False
        elif tag == "pre":
            self._in_selftest = False

    def handle_data(self, data):
        if self._in_selftest:
            self.selftest += data


def selftest(page, runs):
    dom, console, seconds = chromium(page, "#selftest")
    parsed = RunsTable(dom)
    check(not console, "no console message: " + "; ".join(console[:3]))
    check(len(parsed.rows) == runs, f"one table row per run: {len(parsed.rows)} rows, {runs} runs")
    try:
        result = json.loads(parsed.selftest)
    except ValueError:
        check(False, "the self-test wrote its result: " + parsed.selftest[:200])
        return {}, parsed, seconds
    check(result.get("done") is True, "the self-test finished")
    check(result.get("rows") == runs, "the script sees every row")
    check(result.get("run_ascending") and result.get("run_descending"), "a click on 'run' sorts up, a second click down")
    check(result.get("first_ascending") != result.get("first_descending"), "the two sorts put different rows first")
    check(result.get("metric_ascending") is True, f"a click on {result.get('metric')} sorts by its numbers")
    check(result.get("filter_visible") == [result.get("filter_text")],
          f"the filter '{result.get('filter_text')}' shows that run's row alone: {result.get('filter_visible')}")
    check(result.get("filter_none") == 0, "text no row holds shows no row")
    check(result.get("filter_cleared") == runs, "an empty filter shows every row")
    check(result.get("images_sized") == result.get("images"),
          f"every figure has a non-zero size: {result.get('images_sized')} of {result.get('images')}")
    return result, parsed, seconds


with tempfile.TemporaryDirectory() as tmp:
    study = os.path.join(tmp, "study")
    write_run(study, "alpha", 0.9, figures=True)
    write_run(study, "beta", 0.7, violated=True, message=INJECTION, status="failed")  # its message is shown
    write_run(study, "gamma-10", 0.8, figures=True)
    write_run(study, "gamma-9", 0.85)
    # The folder's own figures (a study's `figures:`, a reference table's --figures) come first.
    os.makedirs(os.path.join(study, "figures"))
    with open(os.path.join(study, "figures", "chatter_share.png"), "wb") as f:
        f.write(png(40, 20))
    page, _ = colearn_html(study)
    text = open(page, encoding="utf-8").read()
    check(INJECTION not in text and "&lt;script&gt;document.title" in text, "a run's message is escaped in the page")
    check("http://" not in text.replace('xmlns="http://www.w3.org/2000/svg"', "") and "https://" not in text,
          "the page names nothing on the network")
    dom, console, _ = chromium(page)
    check(not console, "no console message without the self-test: " + "; ".join(console[:3]))
    check("<title>colearn report: study</title>" in dom, "no text of a run ran as script (the title is the page's)")
    result, parsed, seconds = selftest(page, 4)
    check(parsed.scripts == 1, "one script in the page: the message's <script> is text")
    check(result.get("violated_rows") == 1, "the violated certificate's row is flagged")
    check(result.get("images") == 5, "the folder's figure and two runs' figures shown, each accuracy.png (its SVG "
                                      f"linked) and margin.svg: {result.get('images')}")
    check(text.find('src="figures/chatter_share.png"') != -1
          and text.find('src="figures/chatter_share.png"') < text.find('src="alpha/plots/accuracy.png"'),
          "the folder's own figure is shown, before the runs'")
    check(text.count('(<a href="alpha/plots/accuracy.svg">SVG</a>)') == 1, "a PNG's SVG is linked beside it")
    print(f"chromium self-test of 4 runs: {seconds:.1f} s")

    big = os.path.join(tmp, "big")
    for i in range(1000):
        write_run(big, f"point-{i:04d}", (i * 7919 % 1000) / 1000.0, violated=(i % 100 == 0))
    page, build_seconds = colearn_html(big)
    result, parsed, seconds = selftest(page, 1000)
    check(result.get("violated_rows") == 10, "10 of 1,000 rows flagged")
    print(f"1,000 runs: colearn report --html {build_seconds:.2f} s, page {os.path.getsize(page) / 1e6:.2f} MB, "
          f"sort of 1,000 rows in the page {result.get('sort_ms', float('nan')):.1f} ms, chromium {seconds:.1f} s")
    check(result.get("sort_ms", 1e9) < 1000, "sorting 1,000 rows takes under a second")

if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print("all checks passed")
