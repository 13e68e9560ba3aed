"""The digests of the path suites' files, and their check on every read.

Every file a release reads (its manifest, its instances' scenario files, the maps they
name, its fronts) is recorded by SHA-256 in ``suites/digests.json``
(:data:`DIGESTS_FILE`: ``{suite: {path relative to the suites folder: sha256}}``, written
by the release tooling, ``python -m tools.path_suites SUITE --digests-only``; pathbench-v1
to v3 by the bytes they were released with). ``load_suite`` checks every recorded file of
the suite on each load (and that every file its manifest names is recorded),
``Instance.reference`` the bytes of the front it parses, ``Instance.load_problem`` the
scenario and its map. A file that differs from the record, or that the record lacks, is a
:class:`SuiteFileError` naming the file: a released suite is never edited.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping
from pathlib import Path

from pathbench.errors import ValidationError

__all__ = ["DIGESTS_FILE", "SuiteFileError", "read_digests"]

#: The record of every release's files, in the suites folder.
DIGESTS_FILE = "digests.json"


class SuiteFileError(ValidationError):
    """A file of a released suite differs from the digest its release records (or has none)."""


def _file_key(path: Path, root: Path) -> str:
    """``path`` relative to the suites folder ``root``, normalised (``..`` resolved)."""
    return Path(os.path.normpath(os.path.relpath(path, root))).as_posix()


def _recorded(path: Path, digests: Mapping[str, str], root: Path, suite: str) -> str:
    """The key of ``path`` in ``digests``; :class:`SuiteFileError` when it has none."""
    key = _file_key(path, root)
    if key not in digests:
        raise SuiteFileError(
            f"{path}: a file of suite {suite} that its release does not record "
            f"({root / DIGESTS_FILE}); a released suite is never edited: reinstall it"
        )
    return key


def _checked_bytes(path: Path, digests: Mapping[str, str], root: Path, suite: str) -> bytes:
    """The bytes of ``path``, a file of suite ``suite``, after checking them against
    ``digests`` (the release's record); :class:`SuiteFileError` naming the file otherwise."""
    key = _recorded(path, digests, root, suite)
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise SuiteFileError(f"{path}: a file of suite {suite} cannot be read ({exc})") from None
    digest = hashlib.sha256(data).hexdigest()
    if digest != digests[key]:
        raise SuiteFileError(
            f"{path}: a file of suite {suite} differs from the digest its release records "
            f"(sha256 {digest[:12]}, recorded {digests[key][:12]}); a released suite is never "
            "edited: reinstall it"
        )
    return data


def read_digests(root: Path) -> dict[str, dict[str, str]]:
    """The record of every release's file digests (:data:`DIGESTS_FILE` in ``root``)."""
    path = Path(root) / DIGESTS_FILE
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise SuiteFileError(
            f"{path}: the suites' record of digests cannot be read ({exc})"
        ) from None
    if not isinstance(data, dict):
        raise SuiteFileError(f"{path}: the suites' record of digests is not a table")
    return data
