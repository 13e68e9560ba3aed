"""Studies: declared in TOML files, run in parallel, resumable, stored in SQLite.

``load_study(path)`` validates a study file; ``run_study(path, ...)`` runs or
resumes it (``pathbench run``); ``load_results(dir)`` reads what it stored.
Names are imported on first use, so that worker processes, which need only
:mod:`pathbench.study.jobs`, do not pay for pandas.
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "AlgorithmEntry": "spec",
    "ProblemEntry": "spec",
    "StudySpec": "spec",
    "is_study_file": "spec",
    "load_study": "spec",
    "job_seed": "seeds",
    "Results": "results",
    "load_results": "results",
    "ConfigurationChanged": "runner",
    "StudyRun": "runner",
    "run_study": "runner",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name in _EXPORTS:
        value = getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_EXPORTS))
