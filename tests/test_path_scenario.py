"""Scenario files of the path problem: loading, validation messages, overrides, registration."""

from __future__ import annotations

import copy
import hashlib
import math
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import pathbench

ROOT = Path(__file__).resolve().parents[1]
REGISTRY = pathbench.get_registry(ROOT)
pp = sys.modules[REGISTRY.entry("problem", "paper-exp1").factory.__module__]
# The paper's scenarios are frozen: these are the SHA-256 digests of their files.
PAPER_DIGESTS = {
    "paper-exp1": "26d8fda5b6765ac122f1122ca2d609616a4b1d74bd6e2b625bff45b0f5a028d8",
    "paper-exp2": "ae481953d3c7c9458bc924ed9097b594446844934717448dd0d6c566d38b5a2a",
}
PAPER_FILE = pp.SCENARIO_DIR / "paper-exp1.toml"


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        return "inf" if v == math.inf else ("-inf" if v == -math.inf else repr(v))
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    return str(v)


def to_toml(data: dict) -> str:
    """The scenario structure as TOML text (tables, arrays of tables, one level of nesting)."""
    head, body = [], []

    def table(prefix: str, content: dict):
        lines, nested = [], []
        for key, val in content.items():
            if isinstance(val, dict):
                nested.append((f"{prefix}.{key}", val, False))
            elif isinstance(val, list) and val and all(isinstance(x, dict) for x in val):
                nested.extend((f"{prefix}.{key}", x, True) for x in val)
            else:
                lines.append(f"{key} = {_value(val)}")
        return lines, nested

    lines, nested = table("", data)
    head.extend(lines)
    while nested:
        name, content, is_array = nested.pop(0)
        name = name.lstrip(".")
        body.append(f"[[{name}]]" if is_array else f"[{name}]")
        lines, more = table(name, content)
        body.extend(lines)
        nested = more + nested
    return "\n".join(head + body) + "\n"


def paper_data() -> dict:
    with PAPER_FILE.open("rb") as fh:
        return tomllib.load(fh)


def write(tmp_path: Path, data: dict, name: str = "bad.toml") -> Path:
    path = tmp_path / name
    path.write_text(to_toml(data))
    return path


def reasons_of(tmp_path, data, **overrides) -> list[str]:
    with pytest.raises(pathbench.ValidationError) as info:
        pp.load_scenario(write(tmp_path, data), **overrides)
    return info.value.reasons


def test_toml_helper_round_trips_the_paper_file():
    assert tomllib.loads(to_toml(paper_data())) == paper_data()


# -- the shipped files ----------------------------------------------


@pytest.mark.parametrize("name", ["paper-exp1", "paper-exp2"])
def test_the_paper_files_are_unchanged(name):
    shipped = pp.SCENARIO_DIR / f"{name}.toml"
    assert hashlib.sha256(shipped.read_bytes()).hexdigest() == PAPER_DIGESTS[name]
    problem = pp.load_scenario(shipped)
    assert problem.name == name and problem.n_obstacles == 6 and len(problem.sources.positions) == 2


def test_registered_problems_and_descriptions():
    assert {"paper-exp1", "paper-exp2"} <= set(REGISTRY.names("problem"))
    entry = REGISTRY.entry("problem", "paper-exp2")
    assert "U-shaped" in entry.description
    assert set(entry.parameter_names()) == {
        "lines",
        "rows",
        "y_bounds",
        "beta",
        "d_min",
        "d_max",
        "start",
        "target",
        "encoding",
        "waypoints",
        "violation",
    }


def test_overrides_take_effect():
    problem = REGISTRY.load_problem(
        "paper-exp1", lines=19, rows=200, y_bounds=[-60.0, 40.0], beta=2.0, d_min=1.0, d_max=20.0
    )
    assert (problem.m, problem.n_rows, problem.y_bounds, problem.beta) == (
        19,
        200,
        (-60.0, 40.0),
        2.0,
    )
    assert problem.sources.d_min.tolist() == [1.0, 1.0]
    assert problem.sources.d_max.tolist() == [20.0, 20.0]
    moved = REGISTRY.load_problem("paper-exp1", start=[0.0, 1.0], target=[100.0, 1.0])
    assert moved.start.tolist() == [0.0, 1.0]


def test_unknown_override_suggests_the_closest():
    with pytest.raises(pathbench.ValidationError, match="did you mean 'lines'"):
        REGISTRY.load_problem("paper-exp1", line=19)


@pytest.mark.parametrize(
    ("overrides", "expected"),
    [
        ({"lines": 0}, "paper-exp1.toml: grid.lines (override lines=0): must be at least 1"),
        ({"rows": 0}, "paper-exp1.toml: grid.rows (override rows=0): must be at least 1"),
        ({"lines": 2.5}, "grid.lines (override lines=2.5): must be an integer"),
        ({"beta": 0.0}, "danger.beta (override beta=0.0): must be > 0"),
        ({"y_bounds": (1.0, 5.0)}, "grid.y_bounds (override y_bounds=(1.0, 5.0)): must contain 0"),
        ({"d_min": 20.0}, "danger.sources[1].d_min (override d_min=20.0): d_min must be < d_max"),
        ({"d_max": 5.0}, "danger.sources[0].d_max (override d_max=5.0): d_min must be < d_max"),
        ({"target": (0.0, 0.0)}, "target (override target=(0.0, 0.0)): equals start"),
        ({"start": (25.0, 0.0)}, "start (override start=(25.0, 0.0)): lies inside obstacles[0]"),
        ({"beta": float("nan")}, "danger.beta (override beta=nan): must be finite"),
    ],
)
def test_overrides_are_validated_like_the_file(overrides, expected):
    with pytest.raises(pathbench.ValidationError) as info:
        pp.load_scenario(PAPER_FILE, **overrides)
    assert any(expected in r for r in info.value.reasons), info.value.reasons


# -- bad files ------------------------------------------------------------------


def _set(data, path, value):
    target = data
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = value


BAD = [
    (
        ("obstacles", 2, "vertices"),
        [[0.0, 0.0], [1.0, 1.0]],
        "obstacles[2].vertices: polygon has 2 vertices",
    ),
    (
        ("obstacles", 1, "vertices"),
        [[40, 40], [45, 45], [40, 45], [45, 40]],
        "obstacles[1].vertices: polygon self-intersects",
    ),
    (
        ("obstacles", 3, "vertices"),
        [[40, 40], [42, 42], [44, 44]],
        "obstacles[3].vertices: polygon has zero area",
    ),
    (("obstacles", 0, "vertices", 1, 0), math.nan, "obstacles[0].vertices[1][0]: must be finite"),
    (("obstacles", 0, "vertices", 1), [1.0], "obstacles[0].vertices[1]: must be a point [x, y]"),
    (("danger", "sources", 1, "at", 1), math.inf, "danger.sources[1].at[1]: must be finite"),
    (("danger", "sources", 1, "d_min"), 15.0, "danger.sources[1].d_min: d_min must be < d_max"),
    (("danger", "sources", 0, "d_max"), 2.0, "danger.sources[0].d_min: d_min must be < d_max"),
    (("danger", "sources", 0, "d_min"), -1.0, "danger.sources[0].d_min: must be >= 0"),
    (("danger", "beta"), 0.0, "danger.beta: must be > 0"),
    (("danger", "beta"), -2.0, "danger.beta: must be > 0"),
    (("grid", "lines"), 0, "grid.lines: must be at least 1"),
    (("grid", "rows"), 0, "grid.rows: must be at least 1 (rows = n + 1 with n >= 0)"),
    (("grid", "lines"), "nine", "grid.lines: must be an integer"),
    (("grid", "y_bounds"), [0.0, 50.0], "grid.y_bounds: must contain 0"),
    (("grid", "y_bounds"), [-50.0, -1.0], "grid.y_bounds: must contain 0"),
    (("grid", "y_bounds"), [-50.0], "grid.y_bounds: must be [y_low, y_up]"),
    (("target",), [0.0, 0.0], "target: equals start"),
    (("start",), [25.0, 0.0], "start: lies inside obstacles[0]"),
    (("target",), [60.0, 5.0], "target: lies inside obstacles[2]"),
    (("start", 0), math.inf, "start[0]: must be finite"),
    (("name",), 3, "name: must be a non-empty string"),
    (("obstacles",), {"vertices": [[0, 0]]}, "obstacles: must be an array of tables"),
]


@pytest.mark.parametrize(("where", "value", "expected"), BAD, ids=[b[2] for b in BAD])
def test_each_bad_value_is_named(tmp_path, where, value, expected):
    """Each bad input gives an error naming the file, the field and the index."""
    data = paper_data()
    _set(data, where, value)
    assert any(r.startswith("bad.toml: ") and expected in r for r in reasons_of(tmp_path, data))


def test_start_in_an_occupied_cell_is_rejected(tmp_path):
    """S outside every obstacle but in an occupied cell names the cell and the obstacle."""
    data = {
        "start": [0.0, 0.0],
        "target": [10.0, 0.0],
        "grid": {"lines": 3, "rows": 4, "y_bounds": [-4.0, 4.0]},
        "obstacles": [{"vertices": [[1.0, 0.5], [2.0, 0.5], [2.0, 1.5]]}],
    }
    reasons = reasons_of(tmp_path, data)
    assert reasons == [
        "bad.toml: start: lies in an occupied grid cell (column 0, row 2) overlapping obstacles[0]"
    ]
    data["obstacles"][0]["vertices"] = [[8.0, 0.5], [9.0, 0.5], [9.0, 1.5]]
    assert reasons_of(tmp_path, data) == [
        "bad.toml: target: lies in an occupied grid cell (column 3, row 2) overlapping obstacles[0]"
    ]
    # A finer grid frees the cell again.
    assert pp.load_scenario(write(tmp_path, data), lines=9).m == 9


def test_all_reasons_are_collected(tmp_path):
    data = paper_data()
    data["grid"]["lines"] = 0
    data["danger"]["beta"] = -1.0
    data["obstacles"][4]["vertices"] = [[0.0, 0.0], [1.0, 1.0]]
    data["danger"]["sources"][1]["d_max"] = 1.0
    reasons = reasons_of(tmp_path, data)
    assert len(reasons) == 4
    assert all(r.startswith("bad.toml: ") for r in reasons)


@pytest.mark.parametrize(
    ("where", "typo", "suggestion"),
    [
        ((), "obstacle", "obstacles"),
        (("grid",), "line", "lines"),
        (("grid",), "y_bound", "y_bounds"),
        (("danger",), "betta", "beta"),
        (("danger", "sources", 1), "dmin", "d_min"),
        (("obstacles", 3), "vertex", "vertices"),
    ],
)
def test_unknown_keys_suggest_the_closest(tmp_path, where, typo, suggestion):
    data = paper_data()
    table = data
    for key in where:
        table = table[key]
    table[typo] = 1
    (reason,) = reasons_of(tmp_path, data)
    assert reason.startswith("bad.toml")
    assert f"unknown key {typo!r}; did you mean {suggestion!r}?" in reason
    if where:
        label = ".".join(str(k) for k in where if isinstance(k, str))
        assert label in reason
    if len(where) == 3 or len(where) == 2 and isinstance(where[1], int):
        assert f"[{where[-1]}]" in reason


def test_missing_start_and_defaults(tmp_path):
    reasons = reasons_of(tmp_path, {"target": [1.0, 0.0]})
    assert reasons == ["bad.toml: start: is required"]
    plain = {"start": [0.0, 0.0], "target": [100.0, 0.0]}
    problem = pp.load_scenario(write(tmp_path, plain, "plain.toml"))
    assert (problem.m, problem.n_rows, problem.y_bounds, problem.beta) == (
        9,
        100,
        (-50.0, 50.0),
        3.0,
    )
    assert problem.name == "plain" and problem.n_obstacles == 0
    assert problem.evaluate(np.zeros(9)).F[0].tolist() == [100.0, 0.0]


def test_toml_syntax_error_names_the_file_without_a_traceback(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("start = [0.0, 0.0\ntarget = [1.0, 0.0]\n")
    with pytest.raises(pathbench.ValidationError) as info:
        pp.load_scenario(path)
    (reason,) = info.value.reasons
    assert reason.startswith("broken.toml: TOML syntax error")
    assert info.value.__suppress_context__ and info.value.__cause__ is None


# -- the scenario reader -----------------------------------------------------------


def test_reader_reads_scenarios_and_ignores_other_files(tmp_path):
    scenario = write(tmp_path, copy.deepcopy(paper_data()), "mine.toml")
    problem = REGISTRY.load_problem(str(scenario))
    assert problem.name == "paper-exp1" and problem.n_obstacles == 6
    other = tmp_path / "study.toml"
    other.write_text("[study]\nruns = 3\n")
    assert pp.read_scenario_file(other) is None
    assert pp.read_scenario_file(tmp_path / "notes.txt") is None


def test_reader_raises_for_an_invalid_scenario(tmp_path):
    data = paper_data()
    data["danger"]["beta"] = 0.0
    with pytest.raises(pathbench.ValidationError, match="bad.toml: danger.beta"):
        REGISTRY.read_scenario(write(tmp_path, data))
