"""What the release tools of the path suites share: TOML text, candidate unions, front files.

Not imported at run time: the shipped loader (``problems/path_planning/suite.py``) reads
the data these tools wrote.
"""

from __future__ import annotations

import json
import time
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from pathbench.dominance import non_dominated
from pathbench.errors import ValidationError
from pathbench.indicators import hypervolume
from pathbench.study.jobs import versions

from pathbench_plugins.problems.path_planning.drawing import draw_problem  # isort: skip
from pathbench_plugins.problems.path_planning.suite import ENCODINGS, Suite  # isort: skip

RECIPES = Path(__file__).resolve().parent / "recipes"


def hv_reference(straight: float, shortest: float | None) -> tuple[float, float]:
    """The hypervolume reference point of an instance: ``(max(2L, 2l - L), 2)``.

    ``L`` is the straight start-target distance and ``l`` the shortest length
    on the instance's reference fronts (both encodings together; ``None``
    when both are empty, then ``l = L``). Up to ``l = 1.5 L`` the point is
    ``(2L, 2)``, the paper's (200, 2) for its S-T distance of 100; beyond, it
    is the shortest path plus its detour once more (``l + (l - L)``), so that
    on maps where the shortest path is several times ``L`` a path up to about
    twice the shortest still counts. The danger degree lies in [0, 1], so 2
    bounds it with the same margin on every instance.
    """
    low = float(straight) if shortest is None else float(shortest)
    return (max(2.0 * straight, 2.0 * low - straight), 2.0)


def recipe(name: str) -> dict[str, Any]:
    """The recipe of the release ``name`` (``recipes/<name>.toml``)."""
    return tomllib.loads((RECIPES / f"{name}.toml").read_text(encoding="utf-8"))


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(float(value)) if isinstance(value, float) else str(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} as TOML")


def scenario_toml(data: dict, comment: str) -> str:
    """A scenario's data (the TOML structure of scenario files) as TOML text."""
    lines = [f"# {comment}"]
    for key, value in data.items():
        if not isinstance(value, dict) and key != "obstacles":
            lines.append(f"{key} = {_toml_value(value)}")
    for key in ("grid", "danger"):
        table = data.get(key)
        if not table:
            continue
        lines += ["", f"[{key}]"]
        lines += [f"{k} = {_toml_value(v)}" for k, v in table.items() if k != "sources"]
        for source in table.get("sources", ()):
            lines += ["", f"[[{key}.sources]]"]
            lines += [f"{k} = {_toml_value(v)}" for k, v in source.items()]
    for obstacle in data.get("obstacles", ()):
        lines += ["", "[[obstacles]]", f"vertices = {_toml_value(obstacle['vertices'])}"]
    return "\n".join(lines) + "\n"


class _Candidates:
    """Blocks of candidate decision vectors, each with its source, for a best-known front."""

    def __init__(self, problem):
        self.problem = problem
        self.started = time.perf_counter()
        self.sources: list[dict[str, Any]] = []
        self.Xs: list[np.ndarray] = []
        self.tags: list[np.ndarray] = []

    def add(self, source: dict[str, Any], X) -> None:
        X = np.asarray(X, dtype=np.float64).reshape(-1, self.problem.n_var)
        self.sources.append(source)
        self.Xs.append(X)
        self.tags.append(np.full(len(X), len(self.sources) - 1))

    def front(self, params: dict[str, Any]) -> dict[str, Any]:
        """The non-dominated union (:func:`union_front`) as a front file's data."""
        X, F, tag = union_front(self.problem, self.Xs, self.tags)
        return {
            "provider": "best-known",
            "params": params,
            "sources": self.sources,
            "source": [int(t) for t in tag],
            "seconds": round(time.perf_counter() - self.started, 2),
            "versions": versions(),
            "F": F.tolist(),
            "X": X.tolist(),
        }


def union_front(problem, Xs, tags):
    """``(X, F, tag)``: the non-dominated union of the candidate blocks ``Xs`` (``tags`` their
    source indices), each evaluated by ``problem`` and kept if feasible and exactly feasible;
    of a point found twice the first is kept; sorted by length, then danger."""
    X = np.concatenate(Xs) if len(Xs) else np.empty((0, problem.n_var))
    tag = np.concatenate(tags) if len(tags) else np.empty(0, dtype=int)
    F = np.empty((0, 2))
    if len(X):
        ev = problem.evaluate(X)
        keep = ev.feasible & np.asarray(problem.exact_check(X), bool)
        X, F, tag = X[keep], ev.F[keep], tag[keep]
    if len(F):
        nd = np.flatnonzero(non_dominated(F))
        _, first = np.unique(F[nd], axis=0, return_index=True)
        nd = nd[np.sort(first)]
        nd = nd[np.lexsort((F[nd, 1], F[nd, 0]))]
        X, F, tag = X[nd], F[nd], tag[nd]
    return X, F, tag


def _write_front(front: dict[str, Any], instance, encoding: str, folder, log) -> Path:
    """``front`` with ``instance``'s reference point and its hypervolume there, written to
    ``folder/fronts/<name>.<encoding>.json``; its path."""
    folder = Path(folder)
    (folder / "fronts").mkdir(parents=True, exist_ok=True)
    front["hv_ref"] = list(instance.hv_ref)
    front["hv"] = float(hypervolume(np.asarray(front["F"]), instance.hv_ref)) if front["F"] else 0.0
    path = folder / "fronts" / f"{instance.name}.{encoding}.json"
    path.write_text(json.dumps(front, indent=None) + "\n", encoding="utf-8")
    log(
        f"{instance.name} {encoding}: {len(front['F'])} points, HV {front['hv']:.6f} "
        f"in {front['seconds']} s"
    )
    return path


def _take_new_front(entry: dict, encoding: str, folder: Path, version: str, reasons) -> bool:
    """Point ``entry``'s table of ``encoding`` at the new front in ``folder/fronts`` (when the
    encoding has one), after checking that it leaves the instance's reference point as the
    rule gives it with the other encoding's shortest length; False (and a reason) when the
    front file is missing."""
    if "front" not in entry[encoding]:
        return True
    name = entry["name"]
    file = folder / "fronts" / f"{name}.{encoding}.json"
    if not file.is_file():
        reasons.append(f"{file}: missing (write_{version}_front({name!r}))")
        return False
    front = json.loads(file.read_text(encoding="utf-8"))
    other = entry["lines" if encoding == "waypoints" else "waypoints"]
    shortest = [front["F"][0][0]] + ([other["shortest"]] if "shortest" in other else [])
    ref = hv_reference(entry["straight"], min(shortest))
    if abs(ref[0] - entry["hv_ref"][0]) > 1e-6 or front["hv_ref"] != entry["hv_ref"]:
        reasons.append(f"{name}: the {version} front moves the reference point to {ref}")
    entry[encoding] = {
        "front": f"fronts/{name}.{encoding}.json",
        "points": len(front["F"]),
        "hv": round(front["hv"], 6),
        "shortest": round(front["F"][0][0], 6),
    }
    return True


def v1_front_source(instance, encoding: str) -> tuple[dict[str, Any], np.ndarray]:
    """pathbench-v1's front of ``instance`` in ``encoding`` (the lattice's for the lines) as a
    known source of a later release's union: its provenance and its points."""
    return (
        {
            "algorithm": "pathbench-v1",
            "params": {"front": f"fronts/{instance.name}.{encoding}.json"},
            "seed": 0,
            "fit": "v1-front",
        },
        instance.reference(encoding)["X"],
    )


#: The ``[providers]`` tables of a manifest whose fronts in both encodings are best-known
#: unions (v3's and v4's), as TOML lines.
BEST_KNOWN_PROVIDERS = [
    "[providers.lines]",
    'algorithm = "best-known"',
    "params = {}",
    "",
    "[providers.waypoints]",
    'algorithm = "best-known"',
    "params = { waypoints = 8, map_waypoints = 16 }",
]


def write_manifest(folder: Path, lines: list[str], reasons: list[str]) -> Path:
    """``lines`` as ``folder/suite.toml``, unless ``reasons`` says why not (raised as one
    :class:`~pathbench.errors.ValidationError`, nothing written); the folder."""
    if reasons:
        raise ValidationError(reasons)
    (folder / "suite.toml").write_text("\n".join(lines) + "\n", encoding="utf-8")
    return folder


def _instance_toml(entry: dict) -> list[str]:
    """The ``[[instances]]`` table of a manifest entry, as TOML lines."""
    out = ["", "[[instances]]"]
    for key in ("name", "class", "note", "scenario", "straight", "waypoint_count", "hv_ref"):
        out.append(f"{key} = {_toml_value(entry[key])}")
    for encoding in ENCODINGS:
        out.append(
            f"{encoding} = {{ "
            + ", ".join(f"{k} = {_toml_value(v)}" for k, v in entry[encoding].items())
            + " }"
        )
    return out


def draw_thumbnails(suite: Suite, out: Path, *, size: float = 2.6) -> list[Path]:
    """A PNG per instance in ``out``: its map (the problem's own drawing) with the shortest and
    the safest path of its reference front (waypoints encoding where it has one)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for instance in suite.instances:
        encoding = "waypoints" if "waypoints" in instance.encodings else instance.encodings[0]
        problem = instance.load_problem(encoding)
        X = instance.reference(encoding)["X"]
        X = X[[0, -1]] if len(X) > 1 else X
        fig, ax = plt.subplots(figsize=(size, size))
        draw_problem(problem, ax, X)
        ax.set_title(instance.name, fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
        legend = ax.get_legend()
        if legend is not None:
            legend.remove()
        path = out / f"{instance.name}.png"
        fig.savefig(path, dpi=80, bbox_inches="tight")
        plt.close(fig)
        written.append(path)
    return written


def release_files(name: str, root: Path | None = None) -> list[Path]:
    """Every file the release ``name`` reads: its manifest, each instance's scenario file and
    the map it names (``map =``), each front file; in that order, each once."""
    from pathbench_plugins.problems.path_planning.suite import SUITES_DIR  # isort: skip

    folder = Path(root or SUITES_DIR) / name
    manifest = tomllib.loads((folder / "suite.toml").read_text(encoding="utf-8"))
    files = [folder / "suite.toml"]
    for item in manifest["instances"]:
        scenario = folder / item["scenario"]
        files.append(scenario)
        table = tomllib.loads(scenario.read_text(encoding="utf-8"))
        if isinstance(table.get("map"), str):
            files.append(scenario.parent / table["map"])
        files += [folder / item[e]["front"] for e in ENCODINGS if "front" in item.get(e, {})]
    return list(dict.fromkeys(files))


def record_digests(name: str, root: Path | None = None) -> Path:
    """Record the SHA-256 of every file of the release ``name`` (:func:`release_files`) in the
    suites' record (``digests.json``), the other releases' entries kept; its path."""
    import hashlib

    from pathbench_plugins.problems.path_planning.suite import SUITES_DIR  # isort: skip
    from pathbench_plugins.problems.path_planning.suite_files import (  # isort: skip
        DIGESTS_FILE,
        _file_key,
    )

    root = Path(root or SUITES_DIR)
    record_file = root / DIGESTS_FILE
    record = json.loads(record_file.read_text(encoding="utf-8")) if record_file.is_file() else {}
    record[name] = {
        _file_key(path, root): hashlib.sha256(path.read_bytes()).hexdigest()
        for path in release_files(name, root)
    }
    record = {key: record[key] for key in sorted(record)}
    record_file.write_text(json.dumps(record, indent=1) + "\n", encoding="utf-8")
    return record_file
