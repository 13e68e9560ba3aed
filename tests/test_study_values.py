"""Indicators as registered objects: stored one row per run and indicator, old stores migrated."""

from __future__ import annotations

import shutil
import sqlite3
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pathbench.errors import UnknownNameError
from pathbench.indicators import INDICATORS, hypervolume, indicator_info
from pathbench.registry import DuplicatePluginError, PluginLoadError, Registry
from pathbench.study import load_results
from pathbench.study.store import SCHEMA_VERSION, STORE_NAME, Store

DATA = Path(__file__).parent / "data"


def _schema2_copy(tmp_path: Path) -> Path:
    out = tmp_path / "old"
    out.mkdir()
    shutil.copy(DATA / "schema2-results.sqlite", out / STORE_NAME)
    shutil.copy(DATA / "schema2-study.toml", out / "study.toml")
    return out


def _expected_tidy() -> pd.DataFrame:
    return pd.read_csv(DATA / "schema2-tidy.csv")


def _same_tidy(got: pd.DataFrame, want: pd.DataFrame) -> None:
    key = ["problem", "algorithm", "indicator", "run"]
    got = got.sort_values(key).reset_index(drop=True)
    want = want.sort_values(key).reset_index(drop=True)
    assert got[key].astype(str).equals(want[key].astype(str))
    np.testing.assert_allclose(got["value"], want["value"], rtol=1e-12, equal_nan=True)


def test_a_schema2_store_reads_as_it_did_before_and_after_migration(tmp_path):
    """A store written with the hv/spacing columns gives the same tidy frame read as it
    is (read-only) and after a Store has migrated it to one row per run and indicator."""
    out = _schema2_copy(tmp_path)
    _same_tidy(load_results(out).tidy(), _expected_tidy())
    Store(out / STORE_NAME).close()
    with sqlite3.connect(out / STORE_NAME) as conn:
        columns = [row[1] for row in conn.execute("PRAGMA table_info(runs)")]
        tables = {r[0] for r in conn.execute("SELECT name FROM sqlite_master")}
        version = conn.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone()
        names = {r[0] for r in conn.execute("SELECT DISTINCT indicator FROM run_values")}
    assert "hv" not in columns and "spacing" not in columns
    assert "run_indicators" not in tables and int(version[0]) == SCHEMA_VERSION
    assert names == {"hv", "spacing", "front_size", "igd_plus", "hv_ratio"}
    results = load_results(out)
    _same_tidy(results.tidy(), _expected_tidy())
    X, F = results.front("paper-exp1", "mpso", 0)
    row = results.runs[(results.runs["algorithm"] == "mpso") & (results.runs["run"] == 0)]
    assert hypervolume(F, [200.0, 2.0]) == pytest.approx(float(row["hv"].iloc[0]), rel=1e-12)


def test_an_unknown_stored_indicator_is_kept_by_name(tmp_path):
    """A value of an indicator that no installed plugin registers is read and tidied by name."""
    out = _schema2_copy(tmp_path)
    Store(out / STORE_NAME).close()
    with sqlite3.connect(out / STORE_NAME) as conn:
        conn.execute(
            "INSERT INTO run_values SELECT problem, algorithm, run, 'epsilon', 0.25 * run, 0"
            " FROM runs WHERE status = 'ok'"
        )
    results = load_results(out)
    assert results.indicator_names[-1] == "epsilon"
    tidy = results.tidy()
    eps = tidy[tidy["indicator"] == "epsilon"]
    assert len(eps) == 4 and sorted(eps["value"]) == [0.0, 0.0, 0.25, 0.25]


def test_one_name_per_quantity_and_the_old_spelling_is_an_alias():
    """``hypervolume`` is the earlier name of ``hv``: both find the same indicator."""
    assert indicator_info("hypervolume") is INDICATORS["hv"] is indicator_info("HV")
    assert "hypervolume" not in INDICATORS
    with pytest.raises(UnknownNameError, match="did you mean 'hv_ratio'"):
        indicator_info("hv_ratoi")


def test_add_indicator_registers_a_per_run_indicator_once():
    registry = Registry()

    def extent(F, context):
        """Spread of the front along the first objective."""
        return float(np.ptp(F[:, 0])) if len(F) else float("nan")

    registry.add_indicator("extent", extent, direction="maximise", label="extent f1")
    info = registry.indicators()["extent"]
    assert info.label == "extent f1" and info.higher_is_better is True
    assert info.description == "Spread of the front along the first objective."
    assert list(registry.indicators())[: len(INDICATORS)] == list(INDICATORS)
    with pytest.raises(DuplicatePluginError, match="'extent'"):
        registry.add_indicator("extent", extent, direction="maximise")
    with pytest.raises(DuplicatePluginError, match="'hypervolume'"):
        registry.add_indicator("hv2", extent, direction="maximise", aliases=["hypervolume"])
    with pytest.raises(PluginLoadError, match="direction must be"):
        registry.add_indicator("bad", extent, direction="up")


EXTENT_PLUGIN = '''
import numpy as np


def extent(F, context):
    """Spread of the front along the first objective."""
    return float(np.ptp(F[:, 0])) if len(F) else float("nan")


def register(registry):
    registry.add_indicator("extent", extent, direction="maximise", label="extent f1")
'''


def test_a_plugin_indicator_is_recorded_for_every_run_and_tidied(tmp_path_factory):
    """An indicator added by a workspace plugin is stored for every successful run and its
    tidy value equals its recomputation from the stored final front."""
    from helpers import TOY_STUDY, copy_workspace, write

    from pathbench.study import run_study

    workspace = copy_workspace(tmp_path_factory, "values")
    (workspace / "algorithms" / "extent_indicator.py").write_text(EXTENT_PLUGIN)
    out = tmp_path_factory.mktemp("values-run")
    study = write(out, TOY_STUDY.replace("runs = 3", "runs = 1"))
    run = run_study(study, out=out / "results", workers=1, workspace=workspace, quiet=True)
    assert run.complete
    results = load_results(out / "results", workspace=workspace)
    assert "extent" in results.indicator_names
    tidy = results.tidy()
    extent = tidy[tidy["indicator"] == "extent"]
    assert len(extent) == len(results.runs) == 4
    for row in extent.itertuples():
        _, F = results.front(row.problem, row.algorithm, row.run)
        want = float(np.ptp(F[:, 0])) if len(F) else float("nan")
        np.testing.assert_allclose(row.value, want, equal_nan=True)


def test_claims_come_from_the_study_file_validated_and_unhashed(tmp_path):
    """Claims name algorithm groups; a wrong one is an error with the closest group, and
    adding claims does not change the configuration hash (like the baseline)."""
    from helpers import TOY_STUDY, WORKSPACE, write

    from pathbench.errors import ValidationError
    from pathbench.study.spec import load_study

    plain = load_study(write(tmp_path, TOY_STUDY), workspace=WORKSPACE)
    assert plain.claims == ()
    text = 'claims = [["big", "search"]]\n' + TOY_STUDY
    spec = load_study(write(tmp_path, text, "claims.toml"), workspace=WORKSPACE)
    assert spec.claims == (("big", "search"),)
    assert spec.config_hash() == plain.config_hash()
    assert type(spec).from_normalised(spec.normalised()).claims == spec.claims
    bad = 'claims = [["bigg", "search"], "mpso"]\n' + TOY_STUDY
    with pytest.raises(ValidationError) as err:
        load_study(write(tmp_path, bad, "bad.toml"), workspace=WORKSPACE)
    text = "\n".join(err.value.reasons)
    assert "claims[0][0]" in text and "did you mean 'big'" in text and "claims[1]" in text


def test_executors_come_from_one_table_and_unknown_names_suggest_the_closest(capsys):
    from pathbench.cli import main
    from pathbench.study.executors import EXECUTORS, make_executor

    assert set(EXECUTORS) >= {"local", "dask"}
    with pytest.raises(UnknownNameError, match="did you mean 'local'"):
        make_executor("locale")
    with pytest.raises(SystemExit) as exit_:
        main(["run", "studies/smoke.toml", "--executor", "daks"])
    assert exit_.value.code == 2
    assert "did you mean 'dask'" in capsys.readouterr().err


def test_a_registered_reference_provider_is_validated_and_used(tmp_path_factory, monkeypatch):
    """A provider added to the table is accepted by study validation (its parameters
    checked against its defaults) and its front is the reference of each run's IGD+."""
    from helpers import TOY_STUDY, copy_workspace, write

    from pathbench.errors import ValidationError
    from pathbench.indicators import igd_plus
    from pathbench.study import run_study
    from pathbench.study.providers import PROVIDERS, ReferenceProvider
    from pathbench.study.spec import load_study

    Z = np.array([[0.2, 1.5], [0.6, 0.6], [1.5, 0.2]])

    def fixed(registry, entry, config):
        return np.full((3, 3), config["x"]), Z

    monkeypatch.setitem(PROVIDERS, "fixed", ReferenceProvider("fixed", {"x": 0.5}, fixed))
    workspace = copy_workspace(tmp_path_factory, "provider")
    out = tmp_path_factory.mktemp("provider-run")
    text = TOY_STUDY.replace("runs = 3", 'runs = 1\nreference_front = "fixed"')
    with pytest.raises(ValidationError, match="did you mean 'x'"):
        load_study(
            write(out, text.replace('"fixed"', '{ provider = "fixed", xx = 1 }'), "bad.toml"),
            workspace=workspace,
        )
    run = run_study(
        write(out, text), out=out / "results", workers=1, workspace=workspace, quiet=True
    )
    assert run.complete
    results = load_results(out / "results", workspace=workspace)
    np.testing.assert_array_equal(results.reference_front("toy"), Z)
    for row in results.runs.itertuples():
        _, F = results.front(row.problem, row.algorithm, row.run)
        want = igd_plus(F, Z) if len(F) else float("nan")
        np.testing.assert_allclose(row.igd_plus, want, rtol=1e-12, equal_nan=True)


def test_stored_results_are_what_a_report_reads(tmp_path):
    """Results read from a store satisfy the report's results protocol."""
    from pathbench.report.data import ReportResults

    results = load_results(_schema2_copy(tmp_path))
    assert isinstance(results, ReportResults)
    assert results.merge_notes == [] and results.expected_runs == {}


def test_the_earlier_name_of_hv_in_a_study_file_says_what_to_write(tmp_path):
    from helpers import TOY_STUDY, WORKSPACE, write

    from pathbench.errors import ValidationError
    from pathbench.study.spec import load_study

    text = TOY_STUDY.replace("[indicators.hv]", "[indicators.hypervolume]")
    with pytest.raises(
        ValidationError,
        match=r"'hypervolume' is another name of 'hv'; "
        r"write \[indicators.hv\]",
    ):
        load_study(write(tmp_path, text), workspace=WORKSPACE)
