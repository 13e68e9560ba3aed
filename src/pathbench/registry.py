"""Plugin discovery and lookup by name.

Plugins come from two sources into one registry, looked up in this order:

1. the entry-point groups ``pathbench.problems`` and ``pathbench.algorithms``
   of installed packages; pathbench's own plugins (the path-planning problem,
   MPSO, pymoo's algorithms, the lattice) are installed this way too;
2. the workspace's plugin folders (``problems/`` and ``algorithms/`` by
   default), each package or module in them loaded by path under a private
   module prefix, never as a top-level ``problems`` or ``algorithms`` module.

A plugin module declares what it offers in a ``register(registry)`` function;
importing it changes no shared state. The workspace root is given explicitly
(``workspace=``, the ``--workspace`` option or the ``PATHBENCH_WORKSPACE``
environment variable), else it is the first folder, upward from the current
directory, whose ``pyproject.toml`` has a ``[tool.pathbench]`` table; there
may be none.

A name offered twice is an error naming both sources, except when both are
the same module: a workspace plugin is skipped when an installed entry point
loads it already, that is, when the entry point's module is the same file
(an editable install of the workspace) or a copy of it (every installed file,
bytecode aside, is in the workspace's folder with the same bytes, and the
folder has no Python file the installed copy lacks: a plain install of the
workspace, unchanged since).

Scenario files are problems too: :meth:`Registry.load_problem` takes the path
of a file that a problem plugin's scenario reader knows (readers are chosen
by the file's suffix, as each declares), with the same
overrides as a registered scenario, and a path suffixed with
``@sha256:<hex digest>`` is only read when the file still has that content.
A scenario that reads other files (a map, a map's image), as its plugin's
reader says, is pinned by their content too: ``@files:<hex digest>`` follows,
a digest of each of those files' names and contents.

Plugins also offer what the core runs without naming: suites, indicators,
reference-front providers, default budgets of their problems, figure kinds
and executors (the ``add_*`` methods of :class:`Registry`).
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.metadata
import importlib.util
import inspect
import os
import signal
import sys
import threading
import tomllib
import types
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from . import extensions
from .abilities import Reencodable
from .errors import PathbenchError, UnknownNameError, ValidationError, check_known_keys
from .params import declared_constraints, validate_params

__all__ = [
    "PluginEntry",
    "Registry",
    "PluginLoadError",
    "DuplicatePluginError",
    "find_workspace",
    "discover",
    "get_registry",
]

KINDS = ("problem", "algorithm")
ENTRY_POINT_GROUPS = {"problem": "pathbench.problems", "algorithm": "pathbench.algorithms"}
DEFAULT_PLUGIN_DIRS = ("problems", "algorithms")
WORKSPACE_ENV = "PATHBENCH_WORKSPACE"


class PluginLoadError(PathbenchError):
    """A plugin module could not be imported or registered."""


class DuplicatePluginError(PathbenchError):
    """Two plugins offer the same name."""


@dataclass(frozen=True)
class PluginEntry:
    """One named plugin: how to build it, what it is, and where it came from.

    ``target`` is the factory, or a reference ``"module:attribute"`` to it
    (see :meth:`Registry.add_problem`) that :attr:`factory` imports on first use.
    """

    kind: str
    name: str
    target: Callable[..., Any] | str
    description: str
    source: str

    @property
    def factory(self) -> Callable[..., Any]:
        """The factory (imported now if it was registered by reference)."""
        if isinstance(self.target, str):
            return _resolve(self.target, f"{self.kind} {self.name!r} of {self.source}")
        return self.target

    def parameter_names(self) -> list[str] | None:
        """The keyword parameters the factory accepts, or None if it takes ``**kwargs``."""
        target = self.factory
        if inspect.isclass(target) and hasattr(target, "parameter_names"):
            return list(target.parameter_names())
        sig = inspect.signature(target)
        if any(p.kind is p.VAR_KEYWORD for p in sig.parameters.values()):
            return None
        return [
            p.name
            for p in sig.parameters.values()
            if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD) and p.name != "self"
        ]

    def build(self, **params):
        """Build the plugin; unknown parameters are refused with the closest known one.

        An :class:`~pathbench.Algorithm` checks its declared parameters itself
        when it is constructed; any other factory that declares
        ``parameter_constraints`` has them checked here, before it is called.
        """
        known = self.parameter_names()
        if known is not None:
            reasons = check_known_keys(
                params, known, what=f"parameter of {self.kind} {self.name!r}", where=self.name
            )
            if reasons:
                raise ValidationError(reasons)
        factory = self.factory
        constraints = declared_constraints(factory)
        if constraints is not None and not hasattr(factory, "check_parameters"):
            validate_params(constraints, params, where=self.name)
        try:
            return factory(**params)
        except (ValidationError, UnknownNameError):
            raise
        except (TypeError, ValueError) as exc:
            raise ValidationError(f"{self.name}: {exc}") from exc


def _resolve(reference: str, what: str) -> Callable[..., Any]:
    """The object a ``"module:attribute"`` reference names, its module imported if need be."""
    module_name, _, attribute = reference.partition(":")
    try:
        target = getattr(importlib.import_module(module_name), attribute)
    except Exception as exc:
        raise PluginLoadError(f"{what}: {reference}: {type(exc).__name__}: {exc}") from exc
    if not callable(target):
        raise PluginLoadError(f"{what}: {reference} is not callable")
    return target


def _is_reference(factory: object) -> bool:
    if not isinstance(factory, str):
        return False
    module_name, colon, attribute = factory.partition(":")
    return (
        bool(colon)
        and all(part.isidentifier() for part in module_name.split("."))
        and (attribute.isidentifier())
    )


def _first_line(doc: str | None) -> str:
    doc = inspect.cleandoc(doc or "")
    return doc.splitlines()[0] if doc else ""


class Registry:
    """Named problems and algorithms, plus readers of scenario files."""

    def __init__(self, workspace: Path | None = None):
        self.workspace = workspace
        self._entries: dict[str, dict[str, PluginEntry]] = {k: {} for k in KINDS}
        self._scenario_readers: list[tuple[Callable[..., Any], str, tuple[str, ...]]] = []
        self._scenario_files: list[Callable[[Path], list[Path]]] = []
        self._scenario_sketchers: list[Callable[..., bool]] = []
        self._suites: dict[str, tuple[Callable[[], Any], str]] = {}
        #: name -> (the addition, its source), for providers, figure kinds and executors.
        self._providers: dict[str, tuple[Any, str]] = {}
        self._figure_kinds: dict[str, tuple[str, str]] = {}
        self._executors: dict[str, tuple[Callable[..., Any], str]] = {}
        self._source = "<direct>"
        self.notes: list[str] = []
        #: The built-in indicators first, then those plugins add (name -> Indicator);
        #: built on first use, so that discovery does not import the indicators' libraries.
        self._indicator_table: dict | None = None
        self._indicator_sources: dict[str, str] = {}

    # -- registration (called from plugins' register functions) -----------
    @contextlib.contextmanager
    def _loading(self, source: str) -> Iterator[None]:
        previous, self._source = self._source, source
        try:
            yield
        finally:
            self._source = previous

    def _add(self, kind: str, name: str, factory, description: str | None):
        if not isinstance(name, str) or not name:
            raise PluginLoadError(f"{self._source}: a {kind} needs a non-empty name")
        if isinstance(factory, str):
            if not _is_reference(factory):
                raise PluginLoadError(
                    f"{self._source}: {kind} {name!r}: a factory given by name is "
                    f"'module:attribute', got {factory!r}"
                )
            if not description:
                raise PluginLoadError(
                    f"{self._source}: {kind} {name!r} is given by name ({factory}) and needs "
                    "a description (its module is imported only when it is built)"
                )
        elif not callable(factory):
            raise PluginLoadError(f"{self._source}: {kind} {name!r} has no callable factory")
        existing = self._entries[kind].get(name)
        if existing is not None:
            hint = ""
            if existing.source.startswith("entry point") and self._source.startswith("workspace"):
                hint = (
                    "; if the installed package was built from this workspace, it has changed "
                    "since: reinstall it (an editable install, pip install -e, keeps them one)"
                )
            raise DuplicatePluginError(
                f"two {kind}s named {name!r}: one from {existing.source}, "
                f"one from {self._source}{hint}"
            )
        description = description or _first_line(getattr(factory, "__doc__", None))
        self._entries[kind][name] = PluginEntry(kind, name, factory, description, self._source)

    def add_problem(
        self, name: str, factory: Callable[..., Any] | str, *, description=None
    ) -> None:
        """Offer a problem under ``name``; ``factory(**overrides)`` builds it.

        The description (one line for ``pathbench list``) defaults to the first
        line of the factory's docstring. ``factory`` may also be given as
        ``"module:attribute"`` (an absolute module name, such as
        ``f"{__name__}.model:MyProblem"`` in a plugin package), with a
        ``description``: the module is then imported only when the entry's
        factory is first needed (to build it, or to read its parameters), so
        that discovering the plugins does not import what they run on.
        """
        self._add("problem", name, factory, description)

    def add_algorithm(
        self, name: str, factory: Callable[..., Any] | str, *, description=None
    ) -> None:
        """Offer an algorithm under ``name``; ``factory(**params)`` builds it (and may be a
        ``"module:attribute"`` reference, as for :meth:`add_problem`)."""
        self._add("algorithm", name, factory, description)

    def add_suite(self, name: str, loader: Callable[[], Any]) -> None:
        """Offer a frozen suite of problems under ``name``; ``loader()`` returns it.

        The suite has ``members(classes, encodings, where=...)`` (a study's
        ``[problems]`` selection; each None for all): one mapping per problem
        with ``label`` (unique in the suite), ``id``, ``scenario`` (a file a
        scenario reader reads), ``overrides``, ``hv_ref`` and ``front`` (a
        JSON file with the reference front's ``F`` and ``X``), and optionally
        ``class``, ``note`` and ``provider`` (what computed the front). It
        may have ``description`` and ``excluded()`` (lines on what was left out).
        """
        if name in self._suites:
            raise DuplicatePluginError(
                f"two suites named {name!r}: one from {self._suites[name][1]}, "
                f"one from {self._source}"
            )
        self._suites[name] = (loader, self._source)

    def suite_names(self) -> list[str]:
        return sorted(self._suites)

    def suite(self, name: str):
        """The suite called ``name``; UnknownNameError with the closest known one otherwise."""
        if name not in self._suites:
            raise UnknownNameError("suite", name, sorted(self._suites))
        return self._suites[name][0]()

    def add_indicator(
        self,
        name: str,
        compute: Callable[..., float],
        *,
        direction: str,
        label: str | None = None,
        needs: tuple[str, ...] | list[str] = (),
        description: str | None = None,
        aliases: tuple[str, ...] | list[str] = (),
    ) -> None:
        """Offer a per-run indicator under ``name``.

        ``compute(F, context)`` is its value for a run's final front ``F`` (an
        ``(n, 2)`` array, maybe empty) given a
        :class:`~pathbench.indicators.IndicatorContext`; ``direction`` is
        ``"minimise"`` or ``"maximise"``; ``needs`` names what it reads from the
        context (``"ref"``, ``"reference_front"``); ``label`` heads its columns
        in reports (default: the name). Every study then records it for every
        successful run.
        """
        from .indicators import Indicator

        if not callable(compute):
            raise PluginLoadError(f"{self._source}: indicator {name!r} has no callable compute")
        try:
            indicator = Indicator(
                name,
                compute,
                direction,
                description or _first_line(getattr(compute, "__doc__", None)),
                label=label or "",
                compute=compute,
                needs=tuple(needs),
                aliases=tuple(aliases),
            )
        except ValueError as exc:
            raise PluginLoadError(f"{self._source}: {exc}") from None
        table = self._indicators
        taken = {n: n for n in table} | {
            a: info.name for info in table.values() for a in info.aliases
        }
        for spelling in (name, *indicator.aliases):
            if spelling in taken:
                owner = taken[spelling]
                raise DuplicatePluginError(
                    f"two indicators named {spelling!r}: one from "
                    f"{self._indicator_sources[owner]}, one from {self._source}"
                )
        table[name] = indicator
        self._indicator_sources[name] = self._source

    @property
    def _indicators(self) -> dict:
        if self._indicator_table is None:
            from .indicators import INDICATORS

            self._indicator_table = dict(INDICATORS)
            self._indicator_sources.update({n: "pathbench.indicators" for n in INDICATORS})
        return self._indicator_table

    def indicators(self) -> dict:
        """Every indicator, built-ins first, by name (name -> Indicator)."""
        return dict(self._indicators)

    def _add_named(self, table: dict, what: str, name: str, value) -> None:
        if not isinstance(name, str) or not name:
            raise PluginLoadError(f"{self._source}: a {what} needs a non-empty name")
        if name in table:
            raise DuplicatePluginError(
                f"two {what}s named {name!r}: one from {table[name][1]}, one from {self._source}"
            )
        table[name] = (value, self._source)

    def add_reference_provider(self, provider) -> None:
        """Offer a source of reference fronts that a study's ``reference_front`` names.

        ``provider`` is a :class:`~pathbench.study.providers.ReferenceProvider`;
        the built-ins (:data:`~pathbench.study.providers.PROVIDERS`) keep their names.
        """
        from .study.providers import PROVIDERS, ReferenceProvider

        if not isinstance(provider, ReferenceProvider):
            raise PluginLoadError(
                f"{self._source}: a reference-front provider must be a ReferenceProvider, "
                f"got {type(provider).__name__}"
            )
        if provider.name in PROVIDERS:
            raise DuplicatePluginError(
                f"two reference-front providers named {provider.name!r}: one of pathbench, "
                f"one from {self._source}"
            )
        self._add_named(self._providers, "reference-front provider", provider.name, provider)

    def reference_providers(self) -> dict:
        """Every reference-front provider by name: pathbench's, then those plugins added."""
        from .study.providers import PROVIDERS

        return dict(PROVIDERS) | {name: p for name, (p, _) in self._providers.items()}

    def add_default_budget(self, kind: type, rule: Callable[[Any], Any]) -> None:
        """Give the problems of ``kind`` (their class, or a runtime-checkable Protocol) the
        budget ``rule(problem)`` (a :class:`~pathbench.Budget`) when a run is given none and
        the algorithm has no default of its own (:meth:`pathbench.Algorithm.default_budget`)."""
        if not isinstance(kind, type) or not callable(rule):
            raise PluginLoadError(
                f"{self._source}: a default budget needs a class and a callable rule"
            )
        extensions.add_default_budget(kind, rule)

    def add_figure_kind(self, name: str, description: str) -> None:
        """Offer a kind of report figure (a plugin's section draws it), accepted by ``figures=``."""
        self._add_named(self._figure_kinds, "figure kind", name, str(description))
        extensions.add_figure_kind(name, str(description))

    def figure_kinds(self) -> dict[str, str]:
        """The figure kinds plugins offered, by name, with their descriptions."""
        return {name: text for name, (text, _) in self._figure_kinds.items()}

    def add_executor(self, name: str, factory: Callable[..., Any]) -> None:
        """Offer an executor for ``pathbench run --executor NAME``.

        ``factory(workers=, scheduler=, workspace=, timeout=)`` builds a
        :class:`~pathbench.study.executors.Executor`; pathbench's own keep their names (a
        plugin's of the same name is refused when executors are looked up).
        """
        if not callable(factory):
            raise PluginLoadError(f"{self._source}: executor {name!r} has no callable factory")
        self._add_named(self._executors, "executor", name, factory)

    def executors(self) -> dict[str, Callable[..., Any]]:
        """The executors plugins offered, by name."""
        return {name: factory for name, (factory, _) in self._executors.items()}

    def executor_source(self, name: str) -> str:
        """Where the executor ``name`` that a plugin offered came from."""
        return self._executors[name][1]

    def add_scenario_reader(
        self,
        reader: Callable[..., Any],
        *,
        suffixes: tuple[str, ...] | list[str] = (),
        files: Callable[[Path], list[Path]] | None = None,
    ) -> None:
        """Offer a reader of scenario files.

        ``suffixes`` (such as ``".toml"``) are those of the files it reads; it is
        asked only about those (about every file when none are given).
        ``reader(path, **overrides)`` returns a problem built from the file
        (with the overrides a registered scenario of the same plugin takes),
        returns None when the file is not of its format, and raises
        :class:`~pathbench.errors.ValidationError` when it is but is invalid.
        ``files(path)``, if given, lists the other files the reader reads for
        ``path`` (none for a file not of its format), so that a study pins
        their content with the scenario's (:meth:`scenario_file_entry`).
        """
        known = tuple(str(s).lower() for s in suffixes)
        if not all(s.startswith(".") and len(s) > 1 for s in known):
            raise PluginLoadError(
                f"{self._source}: a scenario reader's suffixes start with a dot, got {known}"
            )
        self._scenario_readers.append((reader, self._source, known))
        if files is not None:
            self._scenario_files.append(files)

    def scenario_suffixes(self) -> list[str]:
        """The file suffixes the scenario readers declare, each once, in their order."""
        return list(dict.fromkeys(s for _, _, known in self._scenario_readers for s in known))

    def add_scenario_sketcher(self, sketcher: Callable[..., bool]) -> None:
        """Offer a drawing of invalid scenario files, for ``pathbench show``.

        ``sketcher(path, ax, reasons)`` draws on the matplotlib Axes ``ax``
        what it can read of the file, marking the parts the reasons (the
        file's ValidationError) name, and returns True; False when the file
        is not of its format.
        """
        self._scenario_sketchers.append(sketcher)

    def sketch_scenario(self, path: Path, ax, reasons: list[str]) -> bool:
        """Draw an invalid scenario file with the first sketcher that knows it; False if none."""
        return any(sketcher(Path(path), ax, list(reasons)) for sketcher in self._scenario_sketchers)

    def add_note(self, text: str) -> None:
        """Leave a line for ``pathbench list`` (a plugin saying what it needs to offer more)."""
        self.notes.append(str(text))

    # -- lookup ------------------------------------------------------------
    def entries(self, kind: str) -> list[PluginEntry]:
        return [self._entries[kind][n] for n in sorted(self._entries[kind])]

    def names(self, kind: str) -> list[str]:
        return sorted(self._entries[kind])

    def entry(self, kind: str, name: str, *, where: str = "") -> PluginEntry:
        try:
            return self._entries[kind][name]
        except KeyError:
            raise UnknownNameError(kind, name, self._entries[kind], where=where) from None

    def load_problem(self, name: str, *, encoding: str | None = None, **overrides):
        """Build a problem by registered name, or from a scenario file's path, with overrides.

        A path may end in ``@sha256:<hex>`` (see :meth:`scenario_file_entry`):
        the file is then read only if its content still has that digest.
        ``encoding`` (with its options among the keywords the problem's
        factory does not take, e.g. ``waypoints=K``) re-encodes the problem
        through its ``with_encoding`` method; a scenario file reads it itself.
        """
        name = str(name)
        if name not in self._entries["problem"]:
            path, digest, files_digest = split_file_reference(name)
            if digest is not None or path.is_file():
                if encoding is not None:
                    overrides["encoding"] = encoding
                return self.read_scenario(
                    path, digest=digest, files_digest=files_digest, **overrides
                )
            if path.suffix.lower() in self.scenario_suffixes() or ("/" in name or os.sep in name):
                known = ", ".join(self.names("problem")) or "none"
                raise ValidationError(
                    f"{name}: no such file, and no problem of that name (known: {known})"
                )
        entry = self.entry("problem", name)
        if encoding is None:
            return entry.build(**overrides)
        accepted = entry.parameter_names()
        options = {k: v for k, v in overrides.items() if accepted is not None and k not in accepted}
        problem = entry.build(**{k: v for k, v in overrides.items() if k not in options})
        if not isinstance(problem, Reencodable):
            raise ValidationError(
                f"{name}: problem {type(problem).__name__} has only one "
                f"encoding (no with_encoding method)"
            )
        return problem.with_encoding(encoding, **options)

    def check_pinned(self, name: str) -> None:
        """For a problem name pinned to file contents (``path@sha256:...``), refuse with a
        ValidationError if the file, or a file it reads, no longer has that content; a
        registered name passes. A worker that keeps built problems checks this on reuse."""
        name = str(name)
        if name in self._entries["problem"]:
            return
        path, digest, files_digest = split_file_reference(name)
        if digest is not None:
            _check_digest(path, digest)
        if files_digest is not None:
            self._check_files(path, files_digest)

    def load_algorithm(self, name: str, **params):
        """Build an algorithm by registered name with the given parameters."""
        return self.entry("algorithm", name).build(**params)

    def read_scenario(
        self,
        path: Path,
        *,
        digest: str | None = None,
        files_digest: str | None = None,
        **overrides,
    ):
        """The problem a scenario file describes, from the first reader that knows its format.

        With ``digest``, the file must have that SHA-256 content digest, both
        before and after it is read; with ``files_digest``, the files it reads
        (:meth:`scenario_files`) must have that digest (:func:`digest_of_files`).
        """
        path = Path(path)
        if not path.is_file():
            raise ValidationError(f"{path}: no such file")
        if digest is not None:
            _check_digest(path, digest)
        if files_digest is not None:
            self._check_files(path, files_digest)
        suffix = path.suffix.lower()
        for reader, source, suffixes in self._scenario_readers:
            if suffixes and suffix not in suffixes:
                continue
            try:
                problem = reader(path, **overrides) if overrides else reader(path)
            except TypeError as exc:
                if not overrides:
                    raise
                raise ValidationError(
                    f"{path}: the scenario reader of {source} takes no overrides "
                    f"({', '.join(overrides)}): {exc}"
                ) from exc
            if problem is not None:
                if digest is not None:
                    _check_digest(path, digest)
                if files_digest is not None:
                    self._check_files(path, files_digest)
                return problem
        raise ValidationError(f"{path}: no problem plugin reads this kind of scenario file")

    def scenario_file_entry(self, path: str | Path) -> PluginEntry:
        """A problem entry for a scenario file, pinned to the file's current content.

        Its name is the file's absolute path followed by ``@sha256:<digest>``
        (and ``@files:<digest>`` of the files it reads, when it reads others):
        :meth:`load_problem` of that name (in this process or a worker's)
        builds the problem only from that content, so a file edited in
        between is refused instead of mixed in. Raises ValidationError when the
        file cannot be read.
        """
        path = Path(path).resolve()
        digest = file_digest(path)
        name = f"{path}{DIGEST_MARK}{digest}"
        extra = self.scenario_files(path)
        if extra:
            name += f"{FILES_MARK}{digest_of_files(path, extra)}"

        def factory(**overrides):
            return self.load_problem(name, **overrides)

        factory.__doc__ = f"The problem of the scenario file {path.name}, with optional overrides."
        return PluginEntry("problem", name, factory, factory.__doc__, f"scenario file {path}")

    def scenario_files(self, path: str | Path) -> list[Path]:
        """The other files the scenario file ``path`` is read from, as its readers list them
        (absolute paths, each once, in their order; files not found are left out: reading
        the scenario says what is missing)."""
        path = Path(path).resolve()
        found: dict[Path, None] = {}
        for files in self._scenario_files:
            for dependency in files(path):
                dependency = Path(dependency).resolve()
                if dependency != path and dependency.is_file():
                    found.setdefault(dependency)
        return list(found)

    def _check_files(self, path: Path, digest: str) -> None:
        extra = self.scenario_files(path)
        actual = digest_of_files(path, extra) if extra else None
        if actual != digest:
            names = ", ".join(p.name for p in extra) or "none found now"
            raise ValidationError(
                f"{path}: a file this scenario reads ({names}) changed since the study read "
                f"it (files digest {digest[:12]}..., now "
                f"{actual[:12] + '...' if actual else 'none'}); a study runs on one version "
                "of its scenario files"
            )


DIGEST_MARK = "@sha256:"
FILES_MARK = "@files:"


def digest_of_files(scenario: Path, files: list[Path]) -> str:
    """One SHA-256 hex digest of ``files`` (their paths relative to ``scenario``'s folder and
    their contents), in order."""
    h = hashlib.sha256()
    for path in files:
        h.update(os.path.relpath(path, Path(scenario).parent).encode() + b"\0")
        h.update(file_digest(path).encode() + b"\0")
    return h.hexdigest()


def file_digest(path: Path) -> str:
    """The SHA-256 hex digest of a file's bytes; a ValidationError when it cannot be read."""
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except FileNotFoundError:
        raise ValidationError(f"{path}: no such file") from None
    except OSError as exc:
        raise ValidationError(f"{path}: cannot be read: {exc.strerror or exc}") from None


def _is_hex(text: str) -> bool:
    return bool(text) and all(c in "0123456789abcdef" for c in text)


def split_file_reference(name: str) -> tuple[Path, str | None, str | None]:
    """``(path, digest, files digest)`` of ``"path@sha256:digest[@files:digest]"``; None for
    a part that is not there."""
    rest, files = name, None
    head, mark, tail = name.rpartition(FILES_MARK)
    if mark and _is_hex(tail):
        rest, files = head, tail
    head, mark, digest = rest.rpartition(DIGEST_MARK)
    if mark and _is_hex(digest):
        return Path(head), digest, files
    return Path(name), None, None


def _check_digest(path: Path, digest: str) -> None:
    actual = file_digest(path)
    if actual != digest:
        raise ValidationError(
            f"{path}: the file changed since the study read it "
            f"(content sha256 {digest[:12]}..., now {actual[:12]}...); "
            "a study runs on one version of its scenario files"
        )


# -- discovery -------------------------------------------------------------


def _workspace_table(pyproject: Path) -> dict | None:
    try:
        with pyproject.open("rb") as fh:
            data = tomllib.load(fh)
    except (OSError, tomllib.TOMLDecodeError):
        return None
    tool = data.get("tool", {})
    table = tool.get("pathbench") if isinstance(tool, dict) else None
    return table if isinstance(table, dict) else None


def find_workspace(start: Path | None = None) -> Path | None:
    """The workspace root: ``$PATHBENCH_WORKSPACE``, or upward from ``start`` (the cwd)."""
    env = os.environ.get(WORKSPACE_ENV)
    if env and start is None:
        root = Path(env).resolve()
        if not root.is_dir():
            raise PathbenchError(f"{WORKSPACE_ENV}={env}: not a folder")
        return root
    here = Path(start or Path.cwd()).resolve()
    for folder in (here, *here.parents):
        candidate = folder / "pyproject.toml"
        if candidate.is_file() and _workspace_table(candidate) is not None:
            return folder
    return None


def _private_prefix(root: Path) -> str:
    digest = hashlib.sha1(str(root).encode()).hexdigest()[:10]
    return f"_pathbench_ws_{digest}"


def _ensure_package(name: str, path: Path | None) -> None:
    if name in sys.modules:
        return
    module = types.ModuleType(name)
    module.__path__ = [str(path)] if path else []
    sys.modules[name] = module


def _import_by_path(module_name: str, path: Path) -> types.ModuleType:
    if module_name in sys.modules:
        return sys.modules[module_name]
    if path.is_dir():
        spec = importlib.util.spec_from_file_location(
            module_name, path / "__init__.py", submodule_search_locations=[str(path)]
        )
    else:
        spec = importlib.util.spec_from_file_location(module_name, path)
    if spec is None or spec.loader is None:
        raise PluginLoadError(f"{path}: cannot be imported")
    module = importlib.util.module_from_spec(spec)
    sys.modules[module_name] = module
    try:
        spec.loader.exec_module(module)
    except Exception as exc:
        del sys.modules[module_name]
        raise PluginLoadError(f"{path}: import failed: {type(exc).__name__}: {exc}") from exc
    return module


def _call_register(module, registry: Registry, source: str) -> None:
    register = getattr(module, "register", None)
    if register is None:
        # A package without register() (a helper package) offers nothing.
        return
    with registry._loading(source):
        try:
            register(registry)
        except (DuplicatePluginError, PluginLoadError):
            raise
        except Exception as exc:
            raise PluginLoadError(
                f"{source}: register() failed: {type(exc).__name__}: {exc}"
            ) from exc


def _workspace_plugins(root: Path) -> list[tuple[str, Path]]:
    table = _workspace_table(root / "pyproject.toml") or {}
    dirs = table.get("plugin_dirs", list(DEFAULT_PLUGIN_DIRS))
    found = []
    for rel in dirs:
        folder = (root / rel).resolve()
        if not folder.is_dir():
            continue
        for item in sorted(folder.iterdir()):
            if item.name.startswith(("_", ".")):
                continue
            if item.is_dir() and (item / "__init__.py").is_file():
                found.append((rel, item))
            elif item.is_file() and item.suffix == ".py":
                found.append((rel, item))
    return found


def _installed_location(module_name: str) -> Path | None:
    """The file (a module) or folder (a package) an entry point's module would load from."""
    try:
        spec = importlib.util.find_spec(module_name)
    except Exception:  # a broken entry point is reported when it is loaded
        return None
    if spec is None or not spec.origin or not Path(spec.origin).is_file():
        return None
    origin = Path(spec.origin).resolve()
    return origin.parent if spec.submodule_search_locations is not None else origin


def _files(folder: Path) -> dict[str, Path]:
    """Every file under ``folder`` by relative path, bytecode caches aside."""
    return {
        str(p.relative_to(folder)): p
        for p in folder.rglob("*")
        if p.is_file() and "__pycache__" not in p.parts and p.suffix not in (".pyc", ".pyo")
    }


def same_plugin(workspace_item: Path, installed: Path) -> bool:
    """Whether a workspace plugin (file or package folder) is the installed module ``installed``.

    True for the same path, and for a copy: every installed file (bytecode
    aside) is in the workspace's folder with the same bytes, and the
    workspace's folder has no Python file the installed copy lacks.
    """
    item, installed = workspace_item.resolve(), installed.resolve()
    if item == installed:
        return True
    if item.is_file() != installed.is_file() or item.name != installed.name:
        return False
    if item.is_file():
        return item.read_bytes() == installed.read_bytes()
    ours, theirs = _files(item), _files(installed)
    if any(rel.endswith(".py") and rel not in theirs for rel in ours):
        return False
    return all(
        rel in ours and ours[rel].read_bytes() == path.read_bytes() for rel, path in theirs.items()
    )


def _entry_points() -> list[tuple[str, importlib.metadata.EntryPoint]]:
    return [
        (kind, ep)
        for kind in KINDS
        for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUPS[kind])
    ]


def discover(workspace: Path | None = None, *, entry_points: bool = True) -> Registry:
    """A new registry with every plugin of installed packages and of the workspace.

    See the module's documentation for the order and for the same module found twice.
    """
    root = Path(workspace).resolve() if workspace is not None else find_workspace()
    with _sigint_held():
        return _discover(root, entry_points)


@contextlib.contextmanager
def _sigint_held() -> Iterator[None]:
    """Hold a Ctrl-C that arrives while plugins are imported; raise it when they are.

    A KeyboardInterrupt raised inside a compiled extension's initialisation
    (OMPL's bindings, scipy, shapely) does not unwind: it aborts the
    interpreter or comes out as an ``ImportError``. Only in the main thread,
    where Python runs signal handlers.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        if caught and callable(previous):
            previous(signal.SIGINT, None)


def _discover(root: Path | None, entry_points: bool) -> Registry:
    registry = Registry(root)
    found = _entry_points() if entry_points else []
    installed = [loc for _, ep in found if (loc := _installed_location(ep.module)) is not None]
    for _kind, ep in found:
        source = f"entry point {ep.name} = {ep.value} ({ep.group})"
        try:
            target = ep.load()
        except Exception as exc:
            raise PluginLoadError(f"{source}: {type(exc).__name__}: {exc}") from exc
        if isinstance(target, types.ModuleType):
            _call_register(target, registry, source)
        else:
            with registry._loading(source):
                target(registry)
    if root is not None:
        prefix = _private_prefix(root)
        _ensure_package(prefix, None)
        for rel, path in _workspace_plugins(root):
            if any(same_plugin(path, location) for location in installed):
                continue  # loaded already through its entry point
            group = f"{prefix}.{rel.replace('/', '_')}"
            _ensure_package(group, path.parent)
            module = _import_by_path(f"{group}.{path.stem}", path)
            _call_register(module, registry, f"workspace {path}")
    return registry


_CACHE: dict[Path | None, Registry] = {}


def get_registry(workspace: Path | str | None = None) -> Registry:
    """The registry of a workspace (found from the cwd when not given), built once per process."""
    root = Path(workspace).resolve() if workspace is not None else find_workspace()
    if root not in _CACHE:
        _CACHE[root] = discover(root)
    return _CACHE[root]
