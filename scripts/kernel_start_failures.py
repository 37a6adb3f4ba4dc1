"""Which notebooks of an nbmake run failed only because their kernel never started.

Jupyter picks a kernel's TCP ports before the kernel binds them, so two kernels started at
the same moment (``pytest -n 2``) can collide: "ZMQError: Address already in use", then
"Kernel died before replying to kernel_info" (jupyter_client issue 154, nbmake issue 129).
``scripts/test`` runs such notebooks once more, alone. Any other failure is real.

Usage: ``python scripts/kernel_start_failures.py LOG`` prints the failed notebooks, one per
line, and exits 0 if every failure in the pytest log ``LOG`` is a kernel that never started;
otherwise it prints nothing and exits 1.
"""

import re
import sys
from pathlib import Path

#: what nbmake reports when the kernel died or never answered before the first cell
KERNEL_START = ("Kernel died before replying to kernel_info", "Kernel didn't respond in")


def kernel_start_failures(log: str) -> list[str]:
    """The failed notebooks if all of them failed to start their kernel, else []."""
    failed = re.findall(r"^FAILED (\S+?\.ipynb)::", log, flags=re.M)
    # the failure sections: "____ <path> ____" headers up to the next header or summary
    sections = re.split(r"^_{3,} (\S+\.ipynb) _{3,}$", log, flags=re.M)
    reports = dict(zip(sections[1::2], sections[2::2]))
    def kernel_never_started(nb):
        return any(nb.endswith(Path(p).name) and "NBMAKE INTERNAL ERROR" in text
                   and any(k in text for k in KERNEL_START) for p, text in reports.items())
    return failed if failed and all(map(kernel_never_started, failed)) else []


def main(argv=None) -> int:
    args = sys.argv[1:] if argv is None else argv
    notebooks = kernel_start_failures(Path(args[0]).read_text(errors="replace"))
    if notebooks:                   # nothing at all otherwise: an empty line would read, in
        print("\n".join(notebooks))  # scripts/test, as one notebook named "" (the whole repo)
    return 0 if notebooks else 1


if __name__ == "__main__":
    sys.exit(main())
