"""pathbench-v4: pathbench-v3's fronts, united with today's danger-sweep, with certified gaps.

``recipes/pathbench-v4.toml`` holds the danger-sweep settings and the certificate's;
``python -m tools.path_suites pathbench-v4 [INSTANCE ...]`` writes the named instances'
fronts (both encodings; all instances when none is named and no front is written yet), then
the manifest and the release's digests.
"""

from __future__ import annotations

import importlib
import json
import time
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from pathbench.errors import ValidationError
from pathbench.indicators import hypervolume
from pathbench.registry import get_registry
from pathbench.study.jobs import versions

from pathbench_plugins.problems.path_planning.suite import SUITES_DIR, load_suite  # isort: skip

from .common import (
    BEST_KNOWN_PROVIDERS,
    _Candidates,
    _instance_toml,
    recipe,
    record_digests,
    write_manifest,
)

RECIPE = recipe("pathbench-v4")

V3 = "pathbench-v3"
V4 = "pathbench-v4"
#: The danger-sweep settings (levels, sides) whose run fronts each v3 front is united with.
V4_SWEEPS = tuple((int(a), int(b)) for a, b in RECIPE["fronts"]["sweeps"])
V4_MIN_GAIN = float(RECIPE["fronts"]["min_gain"])
#: The certificate's parameters (``certify(problem, ref, **V4_CERTIFICATE)``).
V4_CERTIFICATE = {k: int(RECIPE["certificate"][k]) for k in ("levels", "refine", "sides")}


def _certify(registry):
    """``algorithms/sweep/certify.py``'s ``certify``, from the registered danger-sweep."""
    module = registry.entry("algorithm", "danger-sweep").factory.__module__
    # Imported here: plugins load lazily, so whether another module imported it first
    # depends on what ran before in this process.
    return importlib.import_module(module.rsplit(".", 1)[0] + ".certify").certify


def v4_front(instance, encoding: str, *, registry=None, log=print) -> dict[str, Any]:
    """pathbench-v4's front of ``instance`` (of pathbench-v3) in ``encoding``, certified.

    The candidates are v3's points (first, with their v3 sources), then the front
    of danger-sweep's run at every setting of the recipe. If their non-dominated
    union (every point evaluated by the problem, feasible and exactly feasible)
    has a hypervolume above v3's by more than ``min_gain`` (relative), it is v4's
    front; otherwise v3's points are kept as stored. Either way the front gets
    ``hv`` at v3's reference point, ``hv_upper`` from ``certify`` and the
    certificate's provenance; a front above its bound is refused.
    """
    registry = registry or get_registry()
    problem = instance.load_problem(encoding)
    stored = instance.reference(encoding)
    ref = instance.hv_ref
    hv_v3 = float(hypervolume(stored["F"], ref)) if len(stored["F"]) else 0.0
    started = time.perf_counter()
    candidates = _Candidates(problem)
    v3_file = Path(instance.fronts[encoding]).resolve().relative_to(SUITES_DIR).as_posix()
    tags = np.asarray(stored.get("source", [0] * len(stored["F"])), dtype=int)
    for index, source in enumerate(stored.get("sources", [{}])):
        chosen = tags == index
        if chosen.any():
            candidates.add({**source, "via": v3_file}, stored["X"][chosen])
    runs = []
    for levels, sides in V4_SWEEPS:
        params = {"levels": levels, "sides": sides}
        algorithm = registry.load_algorithm("danger-sweep", **params)
        t0 = time.process_time()
        X = algorithm.run(problem, seed=0).X
        runs.append({"params": params, "points": len(X), "cpu_s": time.process_time() - t0})
        candidates.add({"algorithm": "danger-sweep", "params": params, "seed": 0, "fit": "run"}, X)
    union = candidates.front({})
    hv_union = float(hypervolume(np.asarray(union["F"]), ref)) if union["F"] else 0.0
    if hv_union > hv_v3 * (1.0 + V4_MIN_GAIN):
        front = union
        front["united"] = {"hv_v3": hv_v3, "gain": hv_union / hv_v3 - 1.0 if hv_v3 else None}
    else:
        front = {
            key: stored[key].tolist() if key in ("F", "X") else stored[key]
            for key in ("provider", "params", "sources", "source", "seconds", "versions", "F", "X")
            if key in stored
        }
    front["v3_front"] = v3_file
    front["sweeps"] = runs
    front["hv_ref"] = list(ref)
    front["hv"] = float(hypervolume(np.asarray(front["F"]), ref)) if front["F"] else 0.0
    t0 = time.process_time()
    hv_upper, provenance = _certify(registry)(problem, ref, **V4_CERTIFICATE)
    front["hv_upper"] = float(hv_upper)
    front["gap"] = 1.0 - front["hv"] / front["hv_upper"] if front["hv_upper"] > 0 else 0.0
    front["certificate"] = {
        "algorithm": "danger-sweep certify",
        "params": dict(V4_CERTIFICATE),
        "cpu_s": round(time.process_time() - t0, 2),
        "versions": versions(),
        **provenance,
    }
    front["v4_seconds"] = round(time.perf_counter() - started, 2)
    if front["hv"] > front["hv_upper"]:
        raise ValidationError(
            f"{instance.name} {encoding}: front HV {front['hv']} above hv_upper {hv_upper}"
        )
    log(
        f"{instance.name} {encoding}: {len(front['F'])} points, HV {front['hv']:.6f} "
        f"(v3 {hv_v3:.6f}{', united' if 'united' in front else ''}), "
        f"hv_upper {hv_upper:.6f}, gap {100 * front['gap']:.3f} % in {front['v4_seconds']} s"
    )
    return front


def write_v4_fronts(name: str, folder: Path | None = None, *, log=print) -> list[Path]:
    """Compute pathbench-v4's fronts of instance ``name`` in each of its encodings
    (:func:`v4_front`) into ``folder/fronts/<name>.<encoding>.json``; their paths."""
    folder = Path(folder) if folder is not None else SUITES_DIR / V4
    (folder / "fronts").mkdir(parents=True, exist_ok=True)
    instance = {i.name: i for i in load_suite(V3).instances}[name]
    out = []
    for encoding in instance.encodings:
        front = v4_front(instance, encoding, log=log)
        path = folder / "fronts" / f"{name}.{encoding}.json"
        path.write_text(json.dumps(front, indent=None) + "\n", encoding="utf-8")
        out.append(path)
    return out


def write_v4_manifest(folder: Path | None = None) -> Path:
    """pathbench-v4's ``suite.toml``: v3's instances (their scenario files, by relative path)
    and reference points, the fronts of ``folder/fronts`` with their ``hv``, ``hv_upper`` and
    certified gap; refuses a missing front, a front whose reference point is not v3's, and a
    front above its bound."""
    folder = Path(folder) if folder is not None else SUITES_DIR / V4
    v3 = tomllib.loads((SUITES_DIR / V3 / "suite.toml").read_text(encoding="utf-8"))
    reasons: list[str] = []
    sweeps = ", ".join(f"({a}, {b})" for a, b in V4_SWEEPS)
    cert = V4_CERTIFICATE
    lines = [
        f"# {V4}: a frozen suite of path-planning instances. Never edited in place:",
        "# a change of instance, model or reference solver makes the next version.",
        f'name = "{V4}"',
        f"description = \"pathbench-v1's {len(v3['instances'])} instances with best-known "
        'reference fronts in both encodings, each with its certified gap"',
        "",
        "[rules]",
        'instances = "pathbench-v1\'s scenario files, unchanged"',
        "fronts = \"pathbench-v3's front, or, where it has a larger hypervolume, its "
        f"non-dominated union with danger-sweep's run front at (levels, sides) in {sweeps} "
        '(seed 0); every point feasible and exactly feasible"',
        'hv_upper = "an upper bound of the hypervolume at hv_ref of any set of feasible paths: '
        "shortest free paths among the obstacles and the discs' inscribed "
        f"{cert['sides']}-gons over {cert['levels']} caps and {cert['refine']} bisected ones "
        '(docs/certificate.md); gap = 1 - hv / hv_upper"',
        "hv_ref = \"pathbench-v3's, unchanged (" + v3["rules"]["hv_ref"] + ')"',
        f'map_danger = "{v3["rules"]["map_danger"]}"',
        "",
        *BEST_KNOWN_PROVIDERS,
    ]
    for entry in v3["instances"]:
        entry = dict(entry)
        name = entry["name"]
        for encoding in ("lines", "waypoints"):
            if "front" not in entry[encoding]:
                continue
            file = folder / "fronts" / f"{name}.{encoding}.json"
            if not file.is_file():
                reasons.append(f"{file}: missing (write_v4_fronts({name!r}))")
                continue
            front = json.loads(file.read_text(encoding="utf-8"))
            if front["hv_ref"] != entry["hv_ref"]:
                reasons.append(f"{name} {encoding}: reference point {front['hv_ref']} is not v3's")
            if not front["hv"] <= front["hv_upper"]:
                reasons.append(f"{name} {encoding}: HV {front['hv']} above {front['hv_upper']}")
            entry[encoding] = {
                "front": f"fronts/{name}.{encoding}.json",
                "points": len(front["F"]),
                "hv": round(front["hv"], 6),
                # unrounded: a rounded bound could fall below the front it certifies
                "hv_upper": front["hv_upper"],
                "gap": front["gap"],
                "shortest": round(front["F"][0][0], 6),
                "united": "united" in front,
            }
        # v3's scenario paths lead into pathbench-v1 from a sibling folder: the same from here.
        lines += _instance_toml(entry)
    return write_manifest(folder, lines, reasons)


def build(only: list[str] | None = None, folder: Path | None = None) -> Path:
    """The recipe's build: the fronts of the instances ``only`` (all of v3's when none is
    named and the release has no front yet), the manifest, then the release's digests."""
    folder = Path(folder) if folder is not None else SUITES_DIR / V4
    names = list(only or ())
    if not names and not (folder / "fronts").is_dir():
        names = [i.name for i in load_suite(V3).instances]
    for name in names:
        write_v4_fronts(name, folder)
    write_v4_manifest(folder)
    record_digests(V4, folder.parent)
    return folder


__all__ = ["build", "gaps_table", "v4_front", "write_v4_fronts", "write_v4_manifest"]


def gaps_table(suite=None) -> str:
    """The Markdown table of docs/suite.md: per instance and encoding, the front's points,
    ``hv``, ``hv_upper``, the certified gap, and v3's HV where v4 united it with new points."""
    suite = suite or load_suite(V4)
    rows = [
        "| instance | encoding | points | HV | hv_upper | gap | v3 HV (where united) |",
        "|---|---|---:|---:|---:|---:|---:|",
    ]
    for instance, encoding in suite.select():
        front = instance.reference(encoding)
        united = f"{front['united']['hv_v3']:.4f}" if front.get("united") else ""
        rows.append(
            f"| {instance.name} | {encoding} | {len(front['F'])} | {front['hv']:.4f} "
            f"| {front['hv_upper']:.4f} | {100 * front['gap']:.3f} % | {united} |"
        )
    return "\n".join(rows)
