"""The certificate of every reference front of a suite: hv_upper and the certified gap.

    python tools/sweep/certificate_table.py [--suite pathbench-v3] [--levels 32] [--sides 128]
        [--refine 64] [--only paper-exp1.waypoints,...] [--json out.json]

For each instance and encoding: the stored reference front's hypervolume at
the instance's reference point, ``hv_upper`` from
``algorithms/sweep/certify.py`` (``certify(problem, ref, levels=, sides=)``)
and the certified gap ``1 - HV(front) / hv_upper``, with the CPU time of
the certificate; printed as a Markdown table (the one in
docs/certificate.md), the ``uptime`` load before and after. A front above
its bound would be an error of the bound (or of the front): it is flagged.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import pathbench
from pathbench.indicators import hypervolume

ROOT = Path(__file__).resolve().parents[2]


def _certify():
    registry = pathbench.get_registry(ROOT)
    module = registry.entry("algorithm", "danger-sweep").factory.__module__
    package = sys.modules[module.rsplit(".", 1)[0]]
    return sys.modules[package.__name__ + ".certify"].certify


def main(argv=None) -> int:
    from pathbench_plugins.problems.path_planning.suite import load_suite

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--suite", default="pathbench-v3")
    parser.add_argument("--levels", type=int, default=32)
    parser.add_argument("--sides", type=int, default=128)
    parser.add_argument("--refine", type=int, default=64)
    parser.add_argument("--only", default="")
    parser.add_argument("--json", default="")
    args = parser.parse_args(argv)
    certify = _certify()
    only = set(filter(None, args.only.split(",")))
    uptime = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    print(f"<!-- uptime before: {uptime} -->")
    print(f"<!-- levels {args.levels}, sides {args.sides}, refine {args.refine} -->")
    print("| instance | encoding | points | HV(front) | hv_upper | gap | CPU s |")
    print("|---|---|---:|---:|---:|---:|---:|")
    rows = {}
    for instance, encoding in load_suite(args.suite).select():
        label = f"{instance.name}.{encoding}"
        if only and label not in only:
            continue
        problem = instance.load_problem(encoding)
        ref = instance.reference(encoding)
        hv = hypervolume(np.asarray(ref["F"], float), instance.hv_ref)
        t0 = time.process_time()
        hv_upper, provenance = certify(
            problem, instance.hv_ref, levels=args.levels, sides=args.sides
        )
        cpu = time.process_time() - t0
        gap = 1.0 - hv / hv_upper if hv_upper > 0 else float("nan")
        flag = " **front above the bound**" if hv > hv_upper * (1 + 1e-12) else ""
        print(
            f"| {instance.name} | {encoding} | {len(ref['F'])} | {hv:.4f} | {hv_upper:.4f} "
            f"| {100 * gap:.3f} %{flag} | {cpu:.1f} |"
        )
        sys.stdout.flush()
        rows[label] = {"hv": hv, "hv_upper": hv_upper, "gap": gap, "cpu_s": cpu, **provenance}
    uptime = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    print(f"<!-- uptime after: {uptime} -->")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
