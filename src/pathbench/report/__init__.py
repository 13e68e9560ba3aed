"""The report of a study: the paper's tables and figures, and statistics beyond them.

``build_report(results, out)`` writes ``report.md`` with the tables inline
(and each as CSV and LaTeX under ``tables/``) and the figures linked (each
as PNG and SVG under ``figures/``), and ``report.html``, the same report as
one self-contained page (:mod:`pathbench.report.html`). The report computes
no indicator of a run itself: numbers come from the results store,
:mod:`pathbench.indicators` and :mod:`pathbench.stats` (the hypervolume of a
reference front, the attainment functions by moocore).
:func:`pathbench.report.merge.merge_results` adds the runs of archived
stores (``pathbench report NEW --against OLD``).

Matplotlib is imported on first use of :func:`build_report`, so that the
``pathbench`` command line stays quick to start.
"""

from __future__ import annotations

__all__ = ["Report", "build_report"]


def __getattr__(name: str):
    if name in __all__:
        from . import build

        return getattr(build, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
