"""``python -m walkerbook.studies [--prune]``: list the stored study results that no current
study reads (see :func:`walkerbook.studies.stale_results`), or delete them with ``--prune``."""

import argparse
import sys

from . import stale_results


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--prune", action="store_true", help="delete them (default: list)")
    prune = parser.parse_args(argv).prune
    stale = stale_results()
    for path in stale:
        if prune:
            path.unlink()
        print(f"{'deleted' if prune else 'stale'} {path.name}")
    if not stale:
        print("no stale study results")
    return 0


if __name__ == "__main__":
    sys.exit(main())
