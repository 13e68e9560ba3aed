"""The failures table's one-line error: what went wrong, from a stored traceback or message."""

import math
import traceback
from types import SimpleNamespace

import pandas as pd

from pathbench.report.data import error_summary
from pathbench.report.tables import failures_table


def _traceback_of(exc: BaseException) -> str:
    try:
        raise exc
    except BaseException as caught:  # noqa: BLE001 - the traceback is the point
        return "".join(traceback.format_exception(caught))


def test_error_summary_of_a_traceback_is_the_exception_line():
    """A traceback's summary is its last non-empty line, the exception with its message."""
    text = _traceback_of(ValueError("front holds an infeasible point"))
    assert text.startswith("Traceback")
    assert error_summary(text + "\n\n") == "ValueError: front holds an infeasible point"


def test_error_summary_of_a_chained_traceback_is_the_final_exception():
    """With chained exceptions the summary is the one raised last."""
    try:
        try:
            raise KeyError("inner")
        except KeyError as inner:
            raise RuntimeError("outer") from inner
    except RuntimeError as outer:
        text = "".join(traceback.format_exception(outer))
    assert "KeyError" in text
    assert error_summary(text) == "RuntimeError: outer"


def test_error_summary_of_a_message_is_its_first_line():
    """A message that is not a traceback is summarised by its first non-empty line."""
    assert error_summary("\n  timed out after 5 s  \nwhile evaluating\n") == "timed out after 5 s"


def test_error_summary_of_no_error_is_empty():
    """None, NaN (a missing value in a DataFrame) and blank text give an empty summary."""
    assert [error_summary(v) for v in (None, math.nan, "", "  \n ")] == ["", "", "", ""]


class _Results:
    """The two attributes the failures table reads: the runs and the study's problems."""

    def __init__(self, runs):
        self.runs = runs
        self.study = SimpleNamespace(problems=[SimpleNamespace(label="p")])


def test_failures_table_shows_the_summary_of_each_error():
    """The failures table holds each failed run's summary, not its whole traceback."""
    text = _traceback_of(ZeroDivisionError("division by zero"))
    runs = pd.DataFrame(
        {
            "problem": ["p", "p", "p"],
            "algorithm": ["a", "a", "a"],
            "run": [0, 1, 2],
            "seed": [1, 2, 3],
            "status": ["failed", "ok", "timeout"],
            "error": [text, None, "timed out after 5 s\n(more)"],
        }
    )
    table = failures_table(_Results(runs))
    assert table.data["error"].tolist() == [
        "ZeroDivisionError: division by zero",
        "timed out after 5 s",
    ]
