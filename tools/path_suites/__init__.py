"""Release tooling of the path suites (pathbench-v1, -v2, -v3): generators, best-known fronts,
manifests and thumbnails.

Never imported at run time: a released suite is data (``problems/path_planning/suites/``)
that the plugin's small loader reads. One recipe per release (``recipes/<suite>.toml``)
names its builder (``v1``, ``v2``, ``v3``) and the settings it was made with; run from the
repository's root::

    python -m tools.path_suites pathbench-v3 traps-2 maps-1

A released suite is never rewritten in place: regenerate into a scratch folder
(``--out``) and compare, as ``tests/test_suite.py`` does.
"""
