"""Studies: declared in TOML files, run in parallel, resumable, stored in SQLite.

``load_study(path)`` validates a study file; ``run_study(path, ...)`` runs or
resumes it (``pathbench run``); ``load_results(dir)`` reads what it stored.
"""

from __future__ import annotations

from .results import Results, load_results
from .runner import ConfigurationChanged, StudyRun, run_study
from .seeds import job_seed
from .spec import AlgorithmEntry, ProblemEntry, StudySpec, is_study_file, load_study

__all__ = [
    "AlgorithmEntry",
    "ConfigurationChanged",
    "ProblemEntry",
    "Results",
    "StudyRun",
    "StudySpec",
    "is_study_file",
    "job_seed",
    "load_results",
    "load_study",
    "run_study",
]
