"""Start-up cost: ``import pathbench``, building paper-exp1, ``pathbench list``.

Each case runs in a fresh interpreter (this one's, ``-c``), one at a time and
in turn, ``--repeats`` times; the figures are the medians over the repeats of
the child's CPU time (user + system, from ``os.wait4``, interpreter start-up
included) and its peak resident memory. CPU time rather than wall time, and
each case as a ratio to ``import numpy`` alone in the same run, since other
processes on the machine stretch both (the load average, what ``uptime``
prints, is given before and after). The cases:

* ``numpy``: ``import numpy``, the yardstick;
* ``import``: ``import pathbench``;
* ``import + paper-exp1``: ``import pathbench; pathbench.load_problem("paper-exp1")``
  (the registry's discovery of every plugin included);
* ``pathbench list``: the command's ``main(["list"])``, output discarded.

Targets: import + paper-exp1 <= 0.5 s of CPU, ``pathbench list`` <= 1 s.

    python benchmarks/bench_startup.py [--repeats 7] [--importtime] [--compare DIR]

``--compare DIR`` measures another checkout too (its ``.venv``'s python, from
DIR), in the same rounds, each case of the two in turn: a change's effect
side by side under the same load.

``--importtime`` then prints the 25 costliest imports of import + paper-exp1
(``python -X importtime``, cumulative microseconds, wall time) to show where
the time goes.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

CASES = {
    "numpy": "import numpy",
    "import": "import pathbench",
    "import + paper-exp1": "import pathbench; pathbench.load_problem('paper-exp1')",
    "pathbench list": (
        "import contextlib, io, sys\n"
        "from pathbench.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    code = main(['list'])\n"
        "sys.exit(code)"
    ),
}
TARGETS = {"import + paper-exp1": 0.5, "pathbench list": 1.0}


def _load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def measure(code: str, python: str = sys.executable, root: Path = ROOT) -> tuple[float, float]:
    """CPU seconds (user + system) and peak RSS in MiB of ``python -c code`` run in ``root``."""
    proc = subprocess.Popen(
        [python, "-c", code],
        cwd=root,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    assert proc.stderr is not None
    err = proc.stderr.read()
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        raise RuntimeError(f"{code!r} failed ({proc.returncode}): {err.decode()[-2000:]}")
    return usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024


def importtime(code: str, top: int = 25) -> list[tuple[int, str]]:
    """The ``top`` costliest imports of ``code``: (cumulative microseconds, module)."""
    out = subprocess.run(
        [sys.executable, "-X", "importtime", "-c", code],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stderr
    rows = []
    for line in out.splitlines():
        parts = line.split("|")
        if len(parts) == 3 and parts[1].strip().isdigit():
            rows.append((int(parts[1]), parts[2].rstrip()))
    return sorted(rows, reverse=True)[:top]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--importtime", action="store_true")
    parser.add_argument("--compare", type=Path, metavar="DIR", default=None)
    args = parser.parse_args(argv)

    checkouts = [("this checkout", sys.executable, ROOT)]
    if args.compare is not None:
        other = args.compare.resolve()
        checkouts.append((str(other), str(other / ".venv" / "bin" / "python"), other))
    for _, python, root in checkouts:  # bytecode and numba's disk cache written first
        measure(CASES["import + paper-exp1"], python, root)
        measure(CASES["pathbench list"], python, root)
    load_before = _load()
    samples = {(label, name): [] for label, _, _ in checkouts for name in CASES}
    for _ in range(args.repeats):
        for name, code in CASES.items():
            for label, python, root in checkouts:
                samples[label, name].append(measure(code, python, root))
    load_after = _load()

    print(f"start-up, median of {args.repeats} fresh interpreters per case")
    print(f"load average (1, 5, 15 min): {load_before} before, {load_after} after")
    for label, python, _ in checkouts:
        cpu = {name: statistics.median(c for c, _ in samples[label, name]) for name in CASES}
        rss = {name: statistics.median(r for _, r in samples[label, name]) for name in CASES}
        print(f"\n{label} ({python})")
        print(f"{'case':<22} {'CPU s':>7} {'x numpy':>8} {'peak RSS':>9}  target")
        for name in CASES:
            target = TARGETS.get(name)
            verdict = ""
            if target is not None:
                verdict = f"<= {target:g} s: {'holds' if cpu[name] <= target else 'MISSED'}"
            print(
                f"{name:<22} {cpu[name]:>7.3f} {cpu[name] / cpu['numpy']:>8.2f} "
                f"{rss[name]:>6.0f} MiB  {verdict}"
            )
    if args.importtime:
        print("\ncostliest imports of import + paper-exp1 in this checkout (cumulative us, wall):")
        for us, module in importtime(CASES["import + paper-exp1"]):
            print(f"{us:>10,}  {module}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
