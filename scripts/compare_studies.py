#!/usr/bin/env python3
"""Compare the stored study results of the current code with those of a git revision, study by
study: identical, or where they differ (largest absolute difference of matching numbers, and
the fields whose structure or text differs). The bookkeeping fields (_inputs, _seconds,
_cpu_seconds, and the wall_time of a stored branch) are not compared.

    .venv/bin/python scripts/compare_studies.py main        # this checkout against main
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

from walkerbook.studies import MODULES, stored_paths

SKIP = {"_inputs", "_seconds", "_cpu_seconds", "_from_cache", "_digest", "wall_time"}


def _differences(a, b, where=""):
    """(largest absolute difference of numbers, list of other differences)."""
    if isinstance(a, dict) and isinstance(b, dict):
        worst, other = 0.0, []
        for key in sorted(set(a) | set(b)):
            if key in SKIP:
                continue
            if key not in a or key not in b:
                other.append(f"{where}/{key}: only in {'new' if key in b else 'old'}")
                continue
            w, o = _differences(a[key], b[key], f"{where}/{key}")
            worst, other = max(worst, w), other + o
        return worst, other
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return 0.0, [f"{where}: length {len(a)} -> {len(b)}"]
        worst, other = 0.0, []
        for i, (x, y) in enumerate(zip(a, b)):
            w, o = _differences(x, y, f"{where}[{i}]")
            worst, other = max(worst, w), other + o
        return worst, other
    numbers = (int, float)
    if isinstance(a, numbers) and isinstance(b, numbers) and not isinstance(a, bool):
        if a == b or (isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b)):
            return 0.0, []
        return abs(a - b) if math.isfinite(a - b) else math.inf, []
    return 0.0, ([] if a == b else [f"{where}: {str(a)[:80]!r} -> {str(b)[:80]!r}"])


def main(rev: str) -> int:
    listing = subprocess.run(["git", "ls-tree", "--name-only", rev, "data/cache/"],
                             capture_output=True, text=True, check=True).stdout.split()
    old_by_name = {name.rsplit("/", 1)[-1].rsplit("-", 1)[0]: name for name in listing}
    for module in MODULES:
        for name, path in stored_paths(module).items():
            if not path.is_file():
                print(f"{name}: not stored for the current code")
                continue
            if name not in old_by_name:
                print(f"{name}: new (not in {rev})")
                continue
            old = json.loads(subprocess.run(["git", "show", f"{rev}:{old_by_name[name]}"],
                                            capture_output=True, text=True, check=True).stdout)
            new = json.loads(path.read_text("utf-8"))
            worst, other = _differences(old, new)
            if worst == 0.0 and not other:
                print(f"{name}: identical")
            else:
                print(f"{name}: largest number difference {worst:.3g}; {len(other)} other "
                      f"differences" + "".join(f"\n    {o}" for o in other[:6]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "main"))
