"""Mean HV ratio per class and encoding of a suite study's store, as Markdown tables.

    python tools/suite_summary.py RESULTS_DIR [--suite pathbench-v3]

Each cell: the mean over the class's problems and their finished runs of the HV
ratio (a run's hypervolume over its reference front's, at the instance's point); a
deterministic algorithm's one run counts once per problem. Timed-out and failed
runs are not in the mean: their count is given apart (none is ever scored 0).
Used to write the README's and docs/suite-report.md's summaries: ``--readme`` prints
the README's one table (per class and encoding: the best algorithm, the best OMPL
planner and the four population-based algorithms).
"""

from __future__ import annotations

import argparse
import sqlite3
import sys
from pathlib import Path

import pandas as pd

from pathbench.registry import get_registry


def frame(results: Path, suite: str) -> pd.DataFrame:
    conn = sqlite3.connect(f"file:{results / 'results.sqlite'}?mode=ro", uri=True)
    runs = pd.read_sql("SELECT problem, algorithm, run, status, cpu_time FROM runs", conn)
    values = pd.read_sql(
        "SELECT problem, algorithm, run, value AS hv_ratio FROM run_values "
        "WHERE indicator = 'hv_ratio'",
        conn,
    )
    conn.close()
    df = runs.merge(values, on=["problem", "algorithm", "run"], how="left")
    classes = {m["label"]: m["class"] for m in get_registry().suite(suite).members()}
    df["class"] = df["problem"].map(classes)
    df["encoding"] = df["problem"].str.rsplit(".", n=1).str[1]
    return df


def tables(df: pd.DataFrame, order: list[str]) -> str:
    out = []
    for encoding in ("lines", "waypoints"):
        part = df[df["encoding"] == encoding]
        if part.empty:
            continue
        done = part[part["status"] == "ok"]
        # Mean per problem first, then over the class's problems.
        per_problem = done.groupby(["class", "problem", "algorithm"])["hv_ratio"].mean()
        by_class = per_problem.groupby(["class", "algorithm"]).mean().unstack("algorithm")
        overall = per_problem.groupby("algorithm").mean()
        counts = part.groupby("class")["problem"].nunique()
        censored = part[part["status"] != "ok"].groupby("algorithm").size()
        algos = [a for a in order if a in by_class.columns]
        out.append(f"**{encoding} encoding**\n")
        out.append("| class | " + " | ".join(algos) + " |")
        out.append("|---|" + "---|" * len(algos))
        rows = [c for c in ("paper", "scattered", "traps", "passages", "danger", "maps")]
        for cls in [c for c in rows if c in by_class.index]:
            row = by_class.loc[cls, algos].round(3)
            best = row.max() if row.nunique() > 1 else None  # no winner where all tie
            cells = [f"**{v:.3f}**" if v == best else f"{v:.3f}" for v in row]
            out.append(f"| {cls} ({counts[cls]}) | " + " | ".join(cells) + " |")
        best = overall[algos].max()
        cells = [
            f"**{overall[a]:.3f}**" if overall[a] == best else f"{overall[a]:.3f}" for a in algos
        ]
        out.append("| all | " + " | ".join(cells) + " |")
        n_censored = int(censored.sum()) if len(censored) else 0
        out.append(f"\nRuns timed out or failed (left out of the means): {n_censored}.\n")
    return "\n".join(out)


#: The README's names of the algorithms it shows.
NAMES = {
    "mpso": "MPSO",
    "wmpso": "WMPSO",
    "nsga2": "NSGA-II",
    "sms-emoa": "SMS-EMOA",
    "danger-sweep": "danger-sweep",
    "ompl-rrtstar": "RRT*",
    "ompl-informed-rrtstar": "informed RRT*",
    "ompl-bitstar": "BIT*",
    "ompl-aorrtc": "AORRTC",
    "ompl-fmt": "FMT*",
    "ompl-rrtconnect": "RRT-Connect",
}
POPULATION = ("mpso", "wmpso", "nsga2", "sms-emoa")
CLASSES = ("paper", "scattered", "traps", "passages", "danger", "maps")


def readme_table(df: pd.DataFrame) -> str:
    """One row per class and encoding: the best algorithm and its mean HV ratio, the best
    OMPL planner, and MPSO, WMPSO, NSGA-II and SMS-EMOA (means as in :func:`tables`)."""
    done = df[df["status"] == "ok"]
    per_problem = done.groupby(["encoding", "class", "problem", "algorithm"])["hv_ratio"].mean()
    by_class = per_problem.groupby(["encoding", "class", "algorithm"]).mean()
    head = "| class (encoding) | best | its HV ratio | best OMPL planner | "
    out = [head + " | ".join(NAMES[a] for a in POPULATION) + " |"]
    out.append("|---|---|---|---|" + "---|" * len(POPULATION))
    for encoding in ("lines", "waypoints"):
        for cls in CLASSES:
            if (encoding, cls) not in by_class.index.droplevel("algorithm"):
                continue
            row = by_class.loc[(encoding, cls)].round(3)
            best = row.idxmax()
            planners = row[[a for a in row.index if a.startswith("ompl-")]]
            planner = (
                f"{NAMES.get(planners.idxmax(), planners.idxmax())} {planners.max():.3f}"
                if len(planners)
                else "-"
            )
            cells = [f"{row[a]:.3f}" if a in row.index else "-" for a in POPULATION]
            out.append(
                f"| {cls} ({encoding}) | {NAMES.get(best, best)} | {row[best]:.3f} | {planner} | "
                + " | ".join(cells)
                + " |"
            )
    return "\n".join(out)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", type=Path)
    parser.add_argument("--suite", default="pathbench-v3")
    parser.add_argument("--readme", action="store_true", help="the README's table only")
    args = parser.parse_args(argv)
    df = frame(args.results, args.suite)
    if args.readme:
        print(readme_table(df))
        return 0
    order = list(dict.fromkeys(df["algorithm"]))
    print(tables(df, order))
    cpu = df[df["status"] == "ok"].groupby("algorithm")["cpu_time"].agg(["mean", "max"])
    print(
        "CPU seconds per run (mean, max): "
        + ", ".join(f"{a} {cpu.loc[a, 'mean']:.3f}/{cpu.loc[a, 'max']:.3f}" for a in order)
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
