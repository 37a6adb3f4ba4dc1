"""Check the rendered book in headless Chromium.

Serves an HTML folder on loopback, opens every content page in Debian's ``chromium``
(headless, no network beyond loopback) and verifies on each page that

- every math element was typeset by MathJax (no raw TeX left, no MathJax error),
- every image loaded (complete, with a non-zero natural width),
- no error output (traceback or stderr cell output) and no Python traceback text appears,
- no script or stylesheet is fetched from another host (the book works offline).

The checks run inside the page: the server appends a small script to every HTML page it
serves, which waits for MathJax, loads any lazy image, and writes its findings into the DOM
that ``chromium --dump-dom`` prints.

Usage: python scripts/check_book.py HTML_DIR [--page NAME.html ...]
Exit status 0 when every page passes, 1 otherwise (each failure is printed).
"""

from __future__ import annotations

import argparse
import functools
import html
import http.server
import io
import json
import re
import shutil
import subprocess
import sys
import tempfile
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

SKIP_PAGES = {"genindex.html", "search.html", "py-modindex.html"}
SKIP_DIRS = {"_static", "_sources", "_images", "reports", "_sphinx_design_static"}
RESULT_ID = "walkerlab-check"

PROBE = r"""
<script>
(function () {
  function report(result) {
    var pre = document.createElement('pre');
    pre.id = '%(id)s';
    pre.textContent = JSON.stringify(result);
    document.body.appendChild(pre);
  }
  function imagesLoaded() {
    var imgs = Array.prototype.slice.call(document.images);
    return Promise.all(imgs.map(function (img) {
      img.loading = 'eager';
      if (img.complete) { return Promise.resolve(); }
      return new Promise(function (ok) {
        img.addEventListener('load', ok); img.addEventListener('error', ok);
      });
    })).then(function () {
      return imgs.filter(function (i) { return !(i.complete && i.naturalWidth > 0); })
                 .map(function (i) { return i.getAttribute('src'); });
    });
  }
  window.addEventListener('load', function () {
    var mj = (window.MathJax && MathJax.startup && MathJax.startup.promise)
             ? MathJax.startup.promise : Promise.resolve();
    mj.then(imagesLoaded).then(function (badImages) {
      var math = Array.prototype.slice.call(document.querySelectorAll('.math'));
      var raw = math.filter(function (m) { return !m.querySelector('mjx-container'); })
                    .map(function (m) { return m.textContent.slice(0, 80); });
      var origin = window.location.origin;
      var external = Array.prototype.slice.call(
          document.querySelectorAll('script[src], link[rel="stylesheet"][href]'))
        .map(function (e) { return e.src || e.href; })
        .filter(function (u) { return u && u.indexOf(origin) !== 0; });
      var errorOutputs = document.querySelectorAll(
          '.output.traceback, .output.stderr, .output.error, .cell_output .traceback').length;
      report({
        math: math.length, raw_math: raw,
        math_errors: document.querySelectorAll('mjx-merror').length,
        math_error_messages: Array.prototype.slice.call(document.querySelectorAll('mjx-merror'))
          .map(function (e) { return e.getAttribute('data-mjx-error') || e.textContent.slice(0, 80); }),
        mathjax_loaded: !!(window.MathJax && MathJax.startup),
        images: document.images.length, bad_images: badImages,
        error_outputs: errorOutputs,
        traceback_text: document.body.innerText.indexOf('Traceback (most recent call last)') >= 0,
        external: external
      });
    }, function (err) { report({probe_error: String(err)}); });
  });
})();
</script>
""" % {"id": RESULT_ID}


class _InjectingHandler(http.server.SimpleHTTPRequestHandler):
    """Serves files; appends the probe script to HTML pages."""

    def log_message(self, *args):  # keep the output to the findings
        pass

    def send_head(self):
        path = Path(self.translate_path(self.path))
        if path.is_dir():
            path = path / "index.html"
        if path.suffix != ".html" or not path.is_file():
            return super().send_head()
        body = path.read_text("utf-8", errors="replace")
        body = body.replace("</body>", PROBE + "</body>", 1) if "</body>" in body else body + PROBE
        data = body.encode("utf-8")
        self.send_response(200)
        self.send_header("Content-Type", "text/html; charset=utf-8")
        self.send_header("Content-Length", str(len(data)))
        self.end_headers()
        return io.BytesIO(data)


def content_pages(html_dir: Path) -> list[str]:
    """Every content page of a built book (relative paths), sorted."""
    pages = []
    for p in sorted(html_dir.rglob("*.html")):
        rel = p.relative_to(html_dir)
        if rel.parts[0] in SKIP_DIRS or rel.name in SKIP_PAGES:
            continue
        pages.append(rel.as_posix())
    return pages


def chromium_binary() -> str:
    for name in ("chromium", "chromium-browser"):
        found = shutil.which(name)
        if found:
            return found
    raise SystemExit("chromium is not installed; scripts/test installs Debian's chromium")


def probe_page(url: str, chromium: str, budget_ms: int = 20000) -> dict:
    """Open ``url`` headless and return the probe's findings (or a failure description)."""
    with tempfile.TemporaryDirectory(prefix="walkerlab-chromium-") as profile:
        cmd = [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
               "--no-first-run", "--disable-background-networking",
               "--disable-component-update", "--disable-sync", "--disable-extensions",
               f"--user-data-dir={profile}", "--window-size=1280,1000",
               f"--virtual-time-budget={budget_ms}", "--dump-dom", url]
        try:
            out = subprocess.run(cmd, capture_output=True, text=True, timeout=120).stdout
        except subprocess.TimeoutExpired:
            return {"probe_error": "chromium timed out after 120 s"}
    match = re.search(r'<pre id="%s"[^>]*>(.*?)</pre>' % RESULT_ID, out, re.S)
    if not match:
        return {"probe_error": "the page never finished loading (no probe result in the DOM)"}
    return json.loads(html.unescape(match.group(1)))


def failures(result: dict) -> list[str]:
    """Human-readable failures of one page's findings (empty when the page passes)."""
    if "probe_error" in result:
        return [result["probe_error"]]
    out = []
    if result["raw_math"]:
        out.append(f"{len(result['raw_math'])} of {result['math']} math elements not typeset, "
                   f"e.g. {result['raw_math'][0]!r}")
    if result["math"] and not result["mathjax_loaded"]:
        out.append("page has math but MathJax did not load")
    if result["math_errors"]:
        msgs = result.get("math_error_messages") or []
        out.append(f"{result['math_errors']} MathJax errors (invalid TeX)"
                   + (f", e.g. {msgs[0]!r}" if msgs else ""))
    if result["bad_images"]:
        out.append(f"images that did not load: {result['bad_images']}")
    if result["error_outputs"]:
        out.append(f"{result['error_outputs']} error/stderr outputs in executed cells")
    if result["traceback_text"]:
        out.append("a Python traceback is shown on the page")
    if result["external"]:
        out.append(f"resources from other hosts (not offline): {result['external']}")
    return out


def check(html_dir: Path, pages: list[str] | None = None) -> dict[str, list[str]]:
    """Probe ``pages`` (default: every content page) of ``html_dir``; page -> failures."""
    html_dir = html_dir.resolve()
    if not (html_dir / "index.html").is_file() and not pages:
        raise SystemExit(f"{html_dir} holds no built book (no index.html)")
    pages = pages or content_pages(html_dir)
    handler = functools.partial(_InjectingHandler, directory=str(html_dir))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    chromium = chromium_binary()
    base = f"http://127.0.0.1:{server.server_address[1]}/"
    try:
        with ThreadPoolExecutor(max_workers=2) as pool:
            results = list(pool.map(lambda p: probe_page(base + p, chromium), pages))
    finally:
        server.shutdown()
    return {page: failures(res) for page, res in zip(pages, results)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("html_dir", type=Path)
    parser.add_argument("--page", action="append", help="check only this page (repeatable)")
    args = parser.parse_args(argv)
    report = check(args.html_dir, args.page)
    bad = {p: f for p, f in report.items() if f}
    for page, found in report.items():
        print(f"{'FAIL' if found else 'ok  '} {page}")
        for f in found:
            print(f"       - {f}")
    print(f"book check: {len(report) - len(bad)} of {len(report)} pages pass")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
