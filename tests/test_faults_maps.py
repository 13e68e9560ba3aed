"""Hostile map files (Moving AI .map and .scen, map_server YAML + PGM) get one clear line
from ``pathbench validate`` naming the file, the field or line, the value and what is
allowed; never a traceback, and never "valid" for a map the model cannot represent."""

from __future__ import annotations

import tracemalloc
from pathlib import Path

import pytest
from helpers import one_clear_line as clear_line
from strategies import path_planning

from pathbench.cli import main
from pathbench.errors import ValidationError
from pathbench.registry import get_registry

mapfiles = path_planning("mapfiles")

YAML = {
    "image": "m.pgm",
    "resolution": "0.5",
    "origin": "[1.0, 2.0, 0.0]",
    "negate": "0",
    "occupied_thresh": "0.65",
    "free_thresh": "0.196",
}


def validate(capsys, path: Path, *argv: str) -> tuple[int, str, str]:
    """Exit code, standard output and standard error of ``pathbench validate path``."""
    code = main(["validate", str(path), *argv])
    out, err = capsys.readouterr()
    return code, out, err


def one_clear_line(err: str, *needles: str) -> None:
    """Exactly one line, holding every needle (helpers.one_clear_line with ``only``)."""
    clear_line(err, *needles, only=True)


def ros_map(folder: Path, pixels: str = "0 255 255 0", size: str = "2 2", **fields) -> Path:
    """A map_server YAML and its plain (P2) PGM in ``folder``; ``fields`` replace YAML's."""
    (folder / "m.pgm").write_text(f"P2\n{size}\n255\n{pixels}\n")
    path = folder / "m.yaml"
    path.write_text("".join(f"{k}: {v}\n" for k, v in {**YAML, **fields}.items()))
    return path


def test_a_well_formed_plain_pgm_map_is_valid(tmp_path, capsys):
    code, out, err = validate(capsys, ros_map(tmp_path))
    assert code == 0 and "valid map (2 x 2 cells of side 0.5, 2 blocked)" in out, (out, err)


# -- a plain PGM's pixels ------------------------------------------------------------------


@pytest.mark.parametrize(
    "pixel, shown",
    [
        ("x7", "'x7'"),  # was a ValueError traceback
        ("1" * 40, "'" + "1" * 40 + "'"),  # was an OverflowError traceback
        ("-300", "'-300'"),  # was accepted (a negative pixel with maxval 255)
        ("2.5", "'2.5'"),
    ],
)
def test_a_plain_pgm_pixel_that_is_no_integer_in_0_to_maxval_is_named(
    tmp_path, capsys, pixel, shown
):
    path = ros_map(tmp_path, pixels=f"0 255\n255 {pixel}")
    code, out, err = validate(capsys, path)
    assert code == 1, (out, err)
    one_clear_line(err, "m.pgm: pixel at image row 1, column 1: ", shown, "0 .. 255")


def test_a_pixel_above_maxval_is_named_by_its_row_and_column(tmp_path, capsys):
    code, _, err = validate(capsys, ros_map(tmp_path, pixels="0 255 256 0"))
    assert code == 1
    one_clear_line(err, "m.pgm: pixel at image row 1, column 0: 256 exceeds maxval 255")


def test_a_plain_pgm_is_read_without_a_python_object_per_pixel(tmp_path):
    """A 4096 x 4096 plain PGM (the largest map) took 950 MB to read as a list of tokens."""
    side = 512
    rows = "\n".join(" ".join(["254"] * side) for _ in range(side))
    path = ros_map(tmp_path, pixels=rows, size=f"{side} {side}", resolution="0.05")
    tracemalloc.start()
    try:
        raster = mapfiles.read_map(path)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert raster.shape == (side, side) and not raster.occupied.any()
    # The file's bytes, int64 pixels and a bool raster are about 17 bytes a pixel (a list of
    # tokens was 65).
    assert peak < 32 * side * side, f"{peak / side**2:.1f} bytes a pixel"


# -- a scenario on a map_server map with a non-finite origin -------------------------------


@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
def test_a_scenario_on_a_map_with_a_non_finite_origin_gets_one_line(tmp_path, capsys, value):
    ros_map(tmp_path, origin=f"[{value}, 0.0, 0.0]")
    toml = tmp_path / "s.toml"
    toml.write_text('map = "m.yaml"\nstart = [0.25, 0.25]\ntarget = [0.75, 0.25]\n')
    code, out, err = validate(capsys, toml)  # was a ValueError traceback
    assert code == 1, (out, err)
    one_clear_line(err, "s.toml", "m.yaml: origin: must be [x, y, yaw] of finite numbers", value)


# -- map_server numbers that the model cannot represent ------------------------------------


@pytest.mark.parametrize(
    "fields, needles",
    [
        ({"origin": "[nan, 0.0, 0.0]"}, ["origin: must be [x, y, yaw] of finite numbers", "nan"]),
        ({"origin": "[0.0, inf, 0.0]"}, ["origin: must be [x, y, yaw] of finite numbers", "inf"]),
        ({"origin": "[0.0, 0.0, nan]"}, ["origin: must be [x, y, yaw] of finite numbers", "nan"]),
        (
            {"origin": "[1e308, 0.0, 0.0]"},
            ["origin and resolution: the map spans [1e+308, 1e+308]", "limit of +-1e+09"],
        ),
        (
            {"resolution": "1e306", "size": "200 1", "pixels": "0 " * 200},  # 2e308: inf
            ["the map spans [1, inf] x [2, 1e+306]", "200 x 1 cells of side 1e+306", "+-1e+09"],
        ),
        ({"resolution": "1e-320"}, ["resolution: must be at least 1e-06", "got 1e-320"]),
        ({"resolution": "1" + "0" * 400}, ["resolution: must be a finite number, got 1000"]),
        ({"resolution": "nan"}, ["resolution: must be a finite number, got nan"]),
        ({"free_thresh": "inf"}, ["free_thresh: must be a finite number, got inf"]),
        (
            {"origin": "[100000.0, 0.0, 0.0]", "resolution": "0.05"},
            ["resolution: 0.05 is too fine for a map 100000 from (0, 0)", "(0.1)", "nearer"],
        ),
    ],
)
def test_map_server_numbers_beyond_the_stated_bounds_are_refused(tmp_path, capsys, fields, needles):
    code, out, err = validate(capsys, ros_map(tmp_path, **fields))
    assert code == 1, (out, err)  # each of these was "valid map"
    one_clear_line(err, "m.yaml: ", *needles)


def test_map_server_numbers_at_the_bounds_are_accepted(tmp_path, capsys):
    # Two cells of 1e-6 at (0, 0), two of 1e-4 at 100 from it (1e-4 >= 1e-6 * 100), and two of
    # 1000 ending 1e9 from it.
    for origin, resolution in [(0.0, "1e-6"), (-100.0, "1e-4"), (1e9 - 2000, "1000")]:
        fields = {"origin": f"[{origin}, 0.0, 0.0]", "resolution": resolution}
        code, out, err = validate(capsys, ros_map(tmp_path, size="2 1", pixels="0 0", **fields))
        assert code == 0 and f"valid map (2 x 1 cells of side {float(resolution):g}" in out, err
    fields = {"origin": f"[{1e9 - 1999}, 0.0, 0.0]", "resolution": "1000"}
    code, out, err = validate(capsys, ros_map(tmp_path, size="2 1", pixels="0 0", **fields))
    assert code == 1 and "beyond pathbench's limit of +-1e+09" in err, (out, err)


# -- a .scen pair's optimal length and map size --------------------------------------------

MAP = "type octile\nheight 2\nwidth 2\nmap\n..\n..\n"


def scen(folder: Path, line: str) -> Path:
    (folder / "m.map").write_text(MAP)
    path = folder / "m.scen"
    path.write_text("version 1\n" + line + "\n")
    return path


@pytest.mark.parametrize("optimal", ["nan", "inf", "-1", "abc"])
def test_a_scen_optimal_length_must_be_a_finite_number_at_least_0(tmp_path, capsys, optimal):
    path = scen(tmp_path, f"0\tm.map\t2\t2\t0\t0\t1\t1\t{optimal}")
    code, out, err = validate(capsys, path, "--pair", "0")  # nan, inf and -1 were valid
    assert code == 1, (out, err)
    one_clear_line(err, "m.scen: line 2: optimal length must be a finite number >= 0", optimal)


def test_a_scen_map_size_beyond_the_map_limit_is_refused(tmp_path, capsys):
    big = "1" + "0" * 400
    path = scen(tmp_path, f"0\tm.map\t{big}\t2\t{big[:-1]}\t0\t1\t1\t1.0")
    code, out, err = validate(capsys, path, "--pair", "0")  # was an OverflowError traceback
    assert code == 1, (out, err)
    one_clear_line(err, "m.scen: line 2: map size 1000", "must be 1 .. 4096 cells a side")


def test_a_scen_pair_for_a_map_of_another_size_is_refused(tmp_path, capsys):
    path = scen(tmp_path, "0\tm.map\t3\t2\t0\t0\t1\t1\t1.0")  # m.map is 2 x 2
    code, out, err = validate(capsys, path, "--pair", "0")  # was valid (its cells misplaced)
    assert code == 1, (out, err)
    one_clear_line(err, "m.scen: line 2: gives a 3 x 2 map (width x height), but m.map is 2 x 2")


# -- a .map's rows and columns against its header ------------------------------------------


def test_a_moving_ai_map_with_rows_beyond_its_height_is_refused_naming_the_line(tmp_path, capsys):
    path = tmp_path / "m.map"
    path.write_text("type octile\nheight 1\nwidth 2\nmap\n..\n@@\n")
    code, out, err = validate(capsys, path)  # was "valid map (2 x 1 ...)", a row dropped
    assert code == 1, (out, err)
    one_clear_line(
        err, "m.map: line 6: a map row beyond the header's height 1 (the file has 2 rows"
    )
    path.write_text("type octile\nheight 1\nwidth 2\nmap\n..\n\n  \n")  # blank lines at the end
    code, out, err = validate(capsys, path)
    assert code == 0 and "valid map (2 x 1 cells" in out, err


def test_a_moving_ai_map_with_fewer_rows_or_other_widths_is_refused(tmp_path, capsys):
    path = tmp_path / "m.map"
    path.write_text("type octile\nheight 2\nwidth 2\nmap\n..\n")
    code, _, err = validate(capsys, path)
    assert code == 1
    one_clear_line(err, "m.map: 1 map rows, the header says 2")
    path.write_text("type octile\nheight 2\nwidth 2\nmap\n..\n...\n")
    code, _, err = validate(capsys, path)
    assert code == 1
    one_clear_line(err, "m.map: line 6: 3 cells, the header says width 2")


# -- scenarios of many obstacles ---------------------------------------------------------


def _squares(n: int) -> list[dict]:
    return [
        {"vertices": [[i % 90 + 0.1, 1.0], [i % 90 + 0.4, 1.0], [i % 90 + 0.4, 1.3]]}
        for i in range(n)
    ]


def test_a_scenario_beyond_the_obstacle_limit_is_refused_before_any_polygon_is_built(
    monkeypatch,
):
    scenario = path_planning("scenario")
    data = {"start": [0.0, 0.0], "target": [100.0, 0.0], "obstacles": _squares(10_001)}
    built = []
    monkeypatch.setattr(scenario.shapely, "Polygon", lambda *a: built.append(a))
    with pytest.raises(ValidationError) as info:
        scenario.parse_scenario(data, origin="many.toml")
    assert "10,001 obstacles" in str(info.value) and "10,000" in str(info.value)
    assert built == []


def test_a_scenario_file_beyond_the_size_limit_is_refused_unread(tmp_path):
    scenario = path_planning("scenario")
    path = tmp_path / "huge.toml"
    path.write_bytes(b"# " + b"x" * scenario.MAX_FILE_BYTES + b"\n")
    with pytest.raises(ValidationError, match=r"huge\.toml: .* bytes, beyond .* limit"):
        scenario.read_toml(path)


def test_the_random_family_is_held_to_the_obstacle_limit():
    with pytest.raises(ValidationError, match="at most 10,000"):
        get_registry().load_problem("random", obstacles=100_000)
