"""One OMPL solve on plain data: bounds, start, goal and a vectorised segment test.

Nothing here knows about problems or encodings. A :class:`PlanningSpace`
describes the plane (axis-aligned ``bounds``, ``start``, ``goal`` and
``free(a, b)``, a vectorised test of segments ``a[i] -> b[i]``); :func:`solve`
builds a fresh OMPL setup inside the call (OMPL objects do not pickle, so
nothing of OMPL leaves it), lets one planner search under a budget of
*checks* and returns the path as a plain ``(V, 2)`` array.

Checks and the budget. OMPL asks two questions, both answered by ``free``:
is a motion (an edge ``s1 -> s2``) free, and is a state (a sampled point,
asked by BIT* and FMT*) free. Each answer is one check. The
:class:`CheckCounter` is shared by the motion validator, the state validity
checker and the planner's termination condition: the planner stops once the
counter reaches its limit, and any question asked after that (a planner
finishes the iteration it is in) is answered "not free" without being
computed or counted, so a solve never spends more checks than it was given.

A solve has a *share* of checks (``checks``) and may be given a larger hard
*limit*: past its share it goes on only while it holds no exact solution,
and stops at its first one. Once the share is spent the objective's cost
threshold is raised to infinity, so that any solution satisfies it: RRT*,
Informed RRT*, BIT* and AORRTC then stop at the first solution they hold
(they publish it to the problem definition only when they stop), FMT* and
RRT-Connect stop at their first solution anyway; the termination condition
also stops a planner whose problem definition already holds an exact
solution. The batch sizes (FMT*'s samples, BIT*'s batch) follow the share.

Determinism: OMPL draws every random number from generators seeded from one
process-wide seed, set by :func:`solve` through ``ompl.util.RNG.setSeed``
before it builds any OMPL object; the same seed and inputs give the same
path. The seed being process-wide, two solves must not run at once in
threads of one process (pathbench's executors run one run per process at
a time).
"""

from __future__ import annotations

import faulthandler
import mmap
import os
import pickle
import signal
import time
import traceback
from dataclasses import dataclass
from typing import Any

import numpy as np

from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou
from pathbench.problem import children_cpu_time
from pathbench.study._lifeline import kill_on_parent_death

from .geometry import SegmentTest

__all__ = ["PLANNERS", "CheckCounter", "PlanningSpace", "Solve", "solve"]

ou.setLogLevel(ou.LOG_NONE)

# pathbench's planner names -> OMPL geometric planner classes. PRM and PRM*
# are left out: they deadlock under a Python termination condition and are
# not reproducible under a timed one.
PLANNERS: dict[str, Any] = {
    "rrtstar": og.RRTstar,
    "informed-rrtstar": og.InformedRRTstar,
    "bitstar": og.BITstar,
    "aorrtc": og.AORRTC,
    "fmt": og.FMT,
    "rrtconnect": og.RRTConnect,
}


@dataclass(frozen=True)
class PlanningSpace:
    """The plane a planner searches: bounds ``(xmin, ymin, xmax, ymax)``, end points, free test."""

    bounds: tuple[float, float, float, float]
    start: np.ndarray
    goal: np.ndarray
    free: SegmentTest
    #: The longest edge a tree planner grows in one step (OMPL's ``range``); None
    #: keeps OMPL's default (a fifth of the bounds' diagonal).
    range: float | None = None


#: The check limit of a solve limited by time instead.
UNLIMITED = 2**62


class CheckCounter:
    """Checks spent against a limit; :meth:`take` refuses once the limit is reached.

    With ``deadline`` (a value of ``time.process_time``), the limit is also reached
    when that CPU time has passed, read every :data:`CLOCK_EVERY` checks: a planner
    that polls its termination condition seldom (AORRTC runs many checks between
    polls) then meets refused checks instead, and stops within a few checks of the
    deadline.
    """

    def __init__(self, limit: int, published=None, deadline: float | None = None):
        self.limit = int(limit)
        self.used = 0
        self.refused = 0
        #: Where the count is also written, check by check (a solve in a child
        #: process publishes it to its parent, which reads it if the child dies).
        self.published = published
        self.deadline = deadline

    def take(self) -> bool:
        if self.used >= self.limit:
            self.refused += 1
            return False
        if (
            self.deadline is not None
            and self.used % CLOCK_EVERY == 0
            and time.process_time() >= self.deadline
        ):
            self.limit = self.used  # spent: the planner's termination condition sees it
            self.refused += 1
            return False
        self.used += 1
        if self.published is not None:
            self.published[0] = self.used
        return True

    @property
    def spent(self) -> bool:
        return self.used >= self.limit


#: Under a seconds budget, a solve reads the CPU clock once every this many checks.
CLOCK_EVERY = 8


@dataclass(frozen=True)
class Solve:
    """What one solve found: the path ``(V, 2)`` (None without an exact solution) and its checks."""

    path: np.ndarray | None
    checks: int
    status: str
    #: The planner held no exact solution when its share was spent and went on.
    extended: bool = False


def _configure(planner, name: str, limit: int, step: float | None) -> None:
    """Sample counts sized to the budget for the planners that sample in batches; the range."""
    if step is not None and hasattr(planner, "setRange"):
        planner.setRange(float(step))
    if name == "fmt":
        # FMT* draws all its samples up front, one state check each, then
        # connects them (several motion checks per sample).
        planner.setNumSamples(int(max(16, limit // 8)))
    elif name == "bitstar":
        planner.setSamplesPerBatch(int(max(10, min(100, limit // 10))))


@dataclass(frozen=True)
class TimeLimit:
    """A solve's CPU seconds instead of checks: ``share`` plays the part of ``checks``
    and ``limit`` that of ``limit`` (None: the share), read on the CPU clock of the
    process that runs the planner."""

    share: float
    limit: float | None = None


def solve(
    space: PlanningSpace,
    planner: str,
    *,
    seed: int,
    checks: int,
    limit: int | None = None,
    seconds: TimeLimit | None = None,
) -> Solve:
    """Plan from ``space.start`` to ``space.goal`` with planner ``planner`` and ``checks`` checks.

    ``seed`` must be a positive integer below 2**32. Returns the best exact
    solution the planner holds when the checks are spent (or when it stops
    on its own, as RRT-Connect does at its first solution), or a
    :class:`Solve` with ``path=None`` when it holds none; an approximate
    solution (OMPL's fallback for an unreached goal) is never returned.
    With ``limit`` (at least ``checks``), a planner that holds no exact
    solution when its ``checks`` are spent goes on until it holds one, and
    stops then, or until ``limit`` checks are spent (see the module's
    docstring); the planner's batches are still sized on ``checks``.
    With ``seconds``, the same in CPU seconds of the planner's process: the
    share and the limit are ``seconds.share`` and ``seconds.limit``, checks
    are counted but not limited, and ``checks`` only sizes the batches.

    For the planners in :data:`ISOLATED`, where the platform can fork, the
    solve runs in a child process (see :func:`_isolated`): a crash inside
    OMPL then ends that child only. The solve is then replayed, in a new
    child, from the same seed and inputs, stopped one check before the
    crash: it retraces the crashed solve up to there (OMPL being
    deterministic) and returns what the planner held, often a path it had
    found before it crashed while improving it. Both children's checks are
    charged, within the solve's limit (the replay stops earlier when the
    limit leaves it fewer); a replay that crashes too is a solve without a
    path, its status naming the signal.
    """
    if not (planner in ISOLATED and hasattr(os, "fork")):
        return _solve(space, planner, seed, checks, limit, seconds=seconds)
    before = children_cpu_time()
    first = _isolated(space, planner, seed, checks, limit, None, seconds)
    if not first.status.startswith(CRASHED):
        return first
    if seconds is None:
        hard = int(checks) if limit is None else max(int(checks), int(limit))
        stop = min(first.checks - 1, hard - first.checks)
    else:  # the replay has what the crashed solve left of the time
        spent = children_cpu_time() - before
        left = max(seconds.share, seconds.limit or 0.0) - spent
        seconds = TimeLimit(min(seconds.share, left), left)
        stop = first.checks - 1 if left > 0 else 0
    if stop < 1:
        return first
    again = _isolated(space, planner, seed, checks, limit, stop, seconds)
    status = (
        f"{again.status}, replayed to check {stop} after {first.status} at check {first.checks}"
    )
    return Solve(again.path, first.checks + again.checks, status, again.extended)


def _solve(
    space: PlanningSpace,
    planner: str,
    seed: int,
    checks: int,
    limit: int | None,
    published=None,
    stop: int | None = None,
    seconds: TimeLimit | None = None,
) -> Solve:
    """:func:`solve` in this process; the counter's count also written to ``published``;
    with ``stop``, the planner stops once it has spent that many checks, whatever its
    share and limit."""
    if planner not in PLANNERS:
        raise ValueError(f"unknown OMPL planner {planner!r}; known: {sorted(PLANNERS)}")
    if not 0 < seed < 2**32:
        raise ValueError(f"OMPL seed must be in 1 .. 2**32 - 1, got {seed}")
    start = np.asarray(space.start, dtype=float)
    goal = np.asarray(space.goal, dtype=float)
    # Each end is tested as the state checker will test it (one point per
    # call): a goal the checker refuses would leave some planners waiting
    # for a valid goal forever, as no check is spent while they wait.
    ends_free = [bool(space.free(p[None], p[None])[0]) for p in (start, goal)]
    if not all(ends_free):
        return Solve(None, 0, "start or goal not free")
    share = int(checks)
    hard = share if limit is None else max(share, int(limit))
    if seconds is not None:
        share = max(share, 1)  # sizes the batches only
        hard = UNLIMITED
    clock = time.process_time()
    deadline = None
    if seconds is not None:
        deadline = clock + (seconds.share if seconds.limit is None else seconds.limit)
    counter = CheckCounter(hard if stop is None else min(hard, int(stop)), published, deadline)
    if share < 1:
        return Solve(None, 0, "no checks to spend")

    ou.RNG.setSeed(int(seed))
    state_space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    xmin, ymin, xmax, ymax = (float(v) for v in space.bounds)
    bounds.setLow(0, xmin)
    bounds.setHigh(0, xmax)
    bounds.setLow(1, ymin)
    bounds.setHigh(1, ymax)
    state_space.setBounds(bounds)
    si = ob.SpaceInformation(state_space)
    free = space.free

    def state_free(state) -> bool:
        if not counter.take():
            return False
        p = np.array([[state[0], state[1]]])
        return bool(free(p, p)[0])

    class _Motions(ob.MotionValidator):
        """Each edge is one call of the vectorised segment test, counted."""

        def checkMotion(self, s1, s2, *rest):  # noqa: N802 - OMPL's name
            if not counter.take():
                return False
            return bool(free(np.array([[s1[0], s1[1]]]), np.array([[s2[0], s2[1]]]))[0])

    si.setStateValidityChecker(state_free)
    validator = _Motions(si)
    si.setMotionValidator(validator)
    si.setup()
    s, g = si.allocState(), si.allocState()
    s[0], s[1] = float(start[0]), float(start[1])
    g[0], g[1] = float(goal[0]), float(goal[1])
    pdef = ob.ProblemDefinition(si)
    pdef.setStartAndGoalStates(s, g)
    objective = ob.PathLengthOptimizationObjective(si)
    pdef.setOptimizationObjective(objective)
    algorithm = PLANNERS[planner](si)
    _configure(algorithm, planner, share, space.range)
    algorithm.setProblemDefinition(pdef)
    algorithm.setup()
    past_share = False
    extended = False

    def done() -> bool:
        nonlocal past_share, extended
        if counter.spent:
            return True
        if seconds is None:
            within_share = counter.used < share
        else:
            elapsed = time.process_time() - clock
            if elapsed >= (seconds.share if seconds.limit is None else seconds.limit):
                return True
            within_share = elapsed < seconds.share
        if within_share:
            return False
        if not past_share:
            # Any solution now satisfies the objective: a planner that holds
            # one stops, one that holds none searches on for its first.
            objective.setCostThreshold(ob.Cost(float("inf")))
            past_share = True
            extended = not pdef.hasExactSolution()
        return bool(pdef.hasExactSolution())

    status = algorithm.solve(ob.PlannerTerminationCondition(done))
    path = None
    if pdef.hasExactSolution():
        geometric = pdef.getSolutionPath()
        n = geometric.getStateCount()
        path = np.array([[geometric.getState(i)[0], geometric.getState(i)[1]] for i in range(n)])
        # The path ends exactly at S and T (OMPL keeps the goal state given).
        path[0], path[-1] = start, goal
    return Solve(path, counter.used, str(status), extended)


#: The planners whose solves run in a forked child (where ``os.fork`` exists):
#: AORRTC, the one seen to crash. A fork costs about 15 ms a solve on this
#: project's test machine, a sixth of a fast run at 8 caps, so the planners
#: that have not crashed run in the process itself.
ISOLATED: frozenset[str] = frozenset({"aorrtc"})
#: How the status of a solve whose child crashed begins.
CRASHED = "OMPL crashed"


def _isolated(space: PlanningSpace, planner: str, seed, checks, limit, stop, seconds=None) -> Solve:
    """:func:`_solve` in a forked child; its result (or its exception) comes back pickled.

    OMPL 2.0.1's AORRTC can crash with a segmentation fault inside its
    neighbour search (seen on the Boston map, deterministic for a seed; at
    its default budget there, 5 to 8 of a run's 8 solves crash). VAMP's
    AORRTC, from which OMPL's comes, fixed a segmentation fault "when no
    neighbors are within the specified distance threshold" in its pull
    request 79 (KavrakiLab/vamp, December 2025); the same cause is likely. A
    crash in the child leaves this process as it was: the solve counts as
    one without a path, charged the checks the child had published (its
    counter writes each one to a shared page), with the status
    ``"OMPL crashed (SIGSEGV)"``; being deterministic, a rerun crashes at the
    same check. A Python exception in the child (one raised by a callback,
    or a Ctrl-C, which reaches both processes) is raised here again. The
    child asks to be killed if this process dies, and is killed and reaped
    if this process stops waiting for it.
    """
    page = mmap.mmap(-1, mmap.PAGESIZE)
    published = memoryview(page).cast("q")
    published[0] = 0
    reader, writer = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: solve, write the outcome, leave at once
        try:
            os.close(reader)
            kill_on_parent_death()
            faulthandler.disable()  # a crash is reported by its status, not a dump
            try:
                solved = _solve(space, planner, seed, checks, limit, published, stop, seconds)
                data = pickle.dumps(("ok", solved))
            except BaseException as exc:  # every exception goes to the parent
                try:
                    data = pickle.dumps(("raise", exc))
                except Exception:  # an exception that does not pickle
                    text = "".join(traceback.format_exception(exc))
                    data = pickle.dumps(("raise", RuntimeError(f"in the OMPL solve: {text}")))
            with os.fdopen(writer, "wb") as out:
                out.write(data)
        finally:
            os._exit(0)
    os.close(writer)
    reaped = False
    try:
        with os.fdopen(reader, "rb") as source:
            data = source.read()
        _, status = os.waitpid(pid, 0)
        reaped = True
    finally:
        if not reaped:  # interrupted while waiting: the child goes too
            try:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
            except (ProcessLookupError, ChildProcessError):
                pass
    spent = int(published[0])
    published.release()
    page.close()
    if data:
        kind, value = pickle.loads(data)
        if kind == "raise":
            raise value
        return value
    if os.WIFSIGNALED(status):
        how = signal.Signals(os.WTERMSIG(status)).name
    else:
        how = f"exit code {os.WEXITSTATUS(status)}"
    return Solve(None, spent, f"{CRASHED} ({how})")
