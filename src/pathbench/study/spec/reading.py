"""Reading a study file: TOML text in, a validated study out, checked against a registry."""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ...errors import ValidationError

if TYPE_CHECKING:
    from ...registry import Registry
    from .model import StudySpec

__all__ = ["read_toml", "is_study_file", "load_study", "default_registry", "resolve_workspace"]


def read_toml(path: Path) -> dict[str, Any]:
    """The parsed TOML of ``path``; every way of failing is one reason naming the file."""
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise ValidationError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise ValidationError(f"{path}: is a folder, not a study file") from None
    except OSError as exc:
        raise ValidationError(f"{path}: cannot be read: {exc.strerror or exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValidationError(f"{path}: not valid TOML: {exc}") from None
    except UnicodeDecodeError as exc:
        raise ValidationError(
            f"{path}: not a text file in UTF-8 (byte {exc.start} cannot be decoded); "
            "a study file is TOML text"
        ) from None
    except RecursionError:
        raise ValidationError(f"{path}: arrays or tables are nested too deeply to read") from None


def is_study_file(path: str | Path) -> bool:
    """True when ``path`` is a TOML file with a top-level ``algorithms`` or ``[study]``."""
    try:
        data = read_toml(Path(path))
    except (ValidationError, OSError):
        return False
    return isinstance(data.get("algorithms"), (dict, list)) or isinstance(data.get("study"), dict)


def load_study(
    path: str | Path, registry: Registry | None = None, *, workspace: str | Path | None = None
) -> StudySpec:
    """Read and validate a study file.

    Names and parameters are checked against ``registry``; when it is None,
    the registry of ``workspace`` (or of the workspace found from the current
    folder, then from the study file's folder) is used.
    """
    from .parse import parse_study

    path = Path(path)
    data = read_toml(path)
    if registry is None:
        registry = default_registry(path, workspace)
    return parse_study(data, source=str(path), registry=registry)


def default_registry(
    study_path: Path | None = None, workspace: str | Path | None = None
) -> Registry:
    """The registry of the explicit workspace, else of the one found from the cwd or the file."""
    from ...registry import get_registry

    return get_registry(resolve_workspace(study_path, workspace))


def resolve_workspace(study_path: Path | None, workspace: str | Path | None) -> Path | None:
    """The workspace root.

    Explicit, else ``$PATHBENCH_WORKSPACE`` or the cwd upward, else upward from the file.
    """
    from ...registry import find_workspace

    if workspace is not None:
        return Path(workspace).resolve()
    root = find_workspace()
    if root is None and study_path is not None:
        root = find_workspace(Path(study_path).resolve().parent)
    return root
