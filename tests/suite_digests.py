"""Digests of what every released path suite loads: its members, their files, their problems.

``python tests/suite_digests.py > tests/data/suite_digests.json`` records them;
``tests/test_suite_digests.py`` compares a fresh reading against the record.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _plain(value, base: Path):
    if isinstance(value, Path):
        return [value.resolve().relative_to(base).as_posix(), _sha(value)]
    if isinstance(value, dict):
        return {str(k): _plain(v, base) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v, base) for v in value]
    return value


def _sha(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _digest(value) -> str:
    return hashlib.sha256(json.dumps(value, sort_keys=True, default=repr).encode()).hexdigest()


def suite_digests(registry, base: Path, names=None) -> dict[str, str]:
    """``{"<suite>/<label>": digest}`` of each member (its mapping, the bytes of the files it
    names, the parameters of the problem it loads), and of each suite's description and
    exclusions; of the suites ``names`` (default: the path suites, those whose files lie
    under ``base``)."""
    out = {}
    if names is None:
        names = [n for n in registry.suite_names() if (base / n).is_dir()]
    for name in names:
        suite = registry.suite(name)
        for member in suite.members():
            problem = registry.load_problem(str(member["scenario"]), **member["overrides"])
            row = _plain(member, base) | {"problem": _plain(dict(problem.parameters), base)}
            out[f"{name}/{member['label']}"] = _digest(row)
        out[f"{name}/excluded"] = _digest(suite.excluded())
        out[f"{name}/description"] = _digest(suite.description)
    return out


if __name__ == "__main__":
    from pathbench.registry import discover

    registry = discover(ROOT)
    base = ROOT / "problems" / "path_planning" / "suites"
    json.dump(suite_digests(registry, base), sys.stdout, indent=1, sort_keys=True)
    sys.stdout.write("\n")
