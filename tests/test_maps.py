"""Readers of real map files against the bundled samples and small hand-made files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from strategies import path_planning

import pathbench

pp = path_planning()
mapfiles = path_planning("mapfiles")
MAPS = pp.SCENARIO_DIR.parent / "maps"


@pytest.mark.parametrize(
    ("name", "shape", "passable"),
    [
        ("empty-32-32.map", (32, 32), 1024),
        ("room-32-32-4.map", (32, 32), 682),
        ("maze-32-32-4.map", (32, 32), 790),
        ("random-32-32-10.map", (32, 32), 922),
        ("den312d.map", (81, 65), 2445),  # 65 wide, 81 high; obstacles '@' and 'T'
        ("warehouse-10-20-10-2-1.map", (63, 161), 5699),  # 161 wide, 63 high; obstacles 'T'
        ("Boston_0_256.map", (256, 256), 47768),
    ],
)
def test_moving_ai_maps_have_their_published_sizes_and_counts(name, shape, passable):
    raster = mapfiles.read_map(MAPS / name)
    assert raster.shape == shape
    assert int((~raster.occupied).sum()) == passable
    assert raster.origin == (0.0, 0.0) and raster.resolution == 1.0


def test_moving_ai_rows_are_flipped_so_world_y_grows_upward(tmp_path):
    """File row 0 is the top: the cell in file row i, column j is [j, j+1] x [H-1-i, H-i]."""
    path = tmp_path / "tiny.map"
    path.write_text("type octile\nheight 2\nwidth 3\nmap\n@..\n..T\n")
    raster = mapfiles.read_map(path)
    assert raster.occupied.tolist() == [[False, False, True], [True, False, False]]
    world = pp.World((1.5, 0.5), (1.5, 1.5), raster.extent, raster=raster)
    assert world.points_free(np.array([[0.5, 1.5], [2.5, 0.5], [0.5, 0.5]])).tolist() == [
        False,
        False,
        True,
    ]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("type octile\nheight 2\nwidth 3\nmap\n@..\n", "1 map rows, the header says 2"),
        ("type octile\nheight 1\nwidth 3\nmap\n@x.\n", "line 5, column 1: unknown terrain 'x'"),
        ("type octile\nheight 1\nwidth 3\nmap\n@.\n", "2 cells, the header says width 3"),
        ("type octile\nheight 9000\nwidth 3\nmap\n", "exceeds the limit of 4096 x 4096"),
        ("height 1\nwidth 1\n", "no 'map' line"),
    ],
)
def test_malformed_moving_ai_maps_are_refused_by_line(tmp_path, text, message):
    path = tmp_path / "bad.map"
    path.write_text(text)
    with pytest.raises(pathbench.ValidationError) as info:
        mapfiles.read_map(path)
    assert any(r.startswith("bad.map: ") and message in r for r in info.value.reasons)


def test_a_scen_pair_gives_cell_centres_on_the_map_beside_it():
    # Line 1 of the file: "5 room-32-32-4.map 32 32 21 14 9 0 23.65685425".
    pair = mapfiles.read_scen_pair(MAPS / "room-32-32-4-random-1.scen", 0)
    assert pair.start == (21.5, 32 - 14 - 0.5) and pair.goal == (9.5, 31.5)
    assert pair.optimal_length == pytest.approx(23.65685425)
    assert pair.map_path.name == "room-32-32-4.map"
    assert mapfiles.scen_pair_count(MAPS / "room-32-32-4-random-1.scen") == 341
    problem = pathbench.load_problem(
        str(MAPS / "room-32-32-4-random-1.scen"), pair=0, encoding="waypoints"
    )
    assert problem.world.points_free(np.array([pair.start, pair.goal])).all()
    assert problem.parameters["octile_optimal"] == pytest.approx(23.65685425)


def test_a_scen_file_without_its_map_names_the_missing_map(tmp_path):
    scen = tmp_path / "x.scen"
    scen.write_text("version 1\n0\tnowhere.map\t4\t4\t0\t0\t1\t1\t1.4\n")
    with pytest.raises(pathbench.ValidationError, match="its map 'nowhere.map' is not beside it"):
        pathbench.load_problem(str(scen), pair=0)


def test_ros_house_map_thresholds_and_unknown_cells():
    """house.pgm uses 0 (occupied), 205 (unknown) and 254 (free): 3,535 / 96,514 / 47,407."""
    blocked = mapfiles.read_map(MAPS / "house.yaml")
    assert blocked.shape == (384, 384)
    assert blocked.origin == (-10.0, -10.0) and blocked.resolution == pytest.approx(0.05)
    assert int(blocked.occupied.sum()) == 3535 + 96514
    free = mapfiles.read_map(MAPS / "house.yaml", unknown="free")
    assert int(free.occupied.sum()) == 3535
    assert blocked.extent[2] == pytest.approx(-10.0 + 384 * 0.05)


def _ros(tmp_path, pixels, maxval=255, plain=False, **yaml):
    rows, cols = pixels.shape
    image = tmp_path / "m.pgm"
    if plain:
        body = "\n".join(" ".join(str(v) for v in row) for row in pixels)
        image.write_text(f"P2\n# made by hand\n{cols} {rows}\n{maxval}\n{body}\n")
    else:
        image.write_bytes(
            f"P5\n# c\n{cols} {rows}\n{maxval}\n".encode() + pixels.astype(np.uint8).tobytes()
        )
    fields = {
        "image": "m.pgm",
        "resolution": 0.5,
        "origin": "[1.0, 2.0, 0.0]",
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
        **yaml,
    }
    path = tmp_path / "m.yaml"
    path.write_text("".join(f"{k}: {v}\n" for k, v in fields.items()))
    return path


@pytest.mark.parametrize("plain", [False, True])
def test_ros_thresholds_negate_and_image_orientation(tmp_path, plain):
    # p = (255 - v) / 255: v=0 -> 1 (occupied), v=100 -> 0.61 (unknown), v=250 -> 0.02 (free).
    pixels = np.array([[0, 100, 250], [250, 250, 0]])
    raster = mapfiles.read_map(_ros(tmp_path, pixels, plain=plain), unknown="free")
    # Image row 0 is the top, so it becomes the raster's last row.
    assert raster.occupied.tolist() == [[False, False, True], [True, False, False]]
    assert raster.origin == (1.0, 2.0) and raster.resolution == 0.5
    blocked = mapfiles.read_map(_ros(tmp_path, pixels, plain=plain))
    assert blocked.occupied.tolist() == [[False, False, True], [True, True, False]]
    negated = mapfiles.read_map(_ros(tmp_path, pixels, plain=plain, negate=1), unknown="free")
    # negate: p = v / 255, so 250 is occupied and 0 free; 100 (0.39) unknown.
    assert negated.occupied.tolist() == [[True, True, False], [False, False, True]]


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ({"origin": "[0.0, 0.0, 0.5]"}, "rotated map"),
        ({"negate": 2}, "negate: must be 0 or 1"),
        ({"mode": "raw"}, "mode: 'raw' is not supported"),
        ({"resolutoin": 0.1}, "did you mean 'resolution'"),
        ({"image": "missing.pgm"}, "'missing.pgm' not found"),
    ],
)
def test_bad_ros_yaml_is_refused_naming_the_field(tmp_path, fields, message):
    path = _ros(tmp_path, np.zeros((2, 2)), **fields)
    with pytest.raises(pathbench.ValidationError) as info:
        mapfiles.read_map(path)
    assert any(message in r for r in info.value.reasons), info.value.reasons


def test_oversized_pgm_is_refused_before_reading_pixels(tmp_path):
    image = tmp_path / "m.pgm"
    image.write_bytes(b"P5\n5000 10\n255\n")
    with pytest.raises(pathbench.ValidationError, match="m.pgm: map of 5000 x 10 cells exceeds"):
        mapfiles.read_pgm(image)


def test_a_bare_map_needs_a_start_and_a_target():
    with pytest.raises(pathbench.ValidationError, match="a map alone has no start and target"):
        pathbench.load_problem(str(MAPS / "maze-32-32-4.map"))
    problem = pathbench.load_problem(
        str(MAPS / "maze-32-32-4.map"),
        start=[1.5, 30.5],
        target=[28.5, 0.5],
        encoding="waypoints",
        waypoints=3,
    )
    assert problem.n_var == 6 and problem.world.raster.shape == (32, 32)
    with pytest.raises(pathbench.ValidationError, match=r"lies in a blocked cell of maze"):
        pathbench.load_problem(
            str(MAPS / "maze-32-32-4.map"),
            start=[0.5, 30.5],
            target=[28.5, 0.5],
            encoding="waypoints",
        )


def test_a_toml_scenario_references_a_map_beside_it(tmp_path):
    (tmp_path / "rooms.map").write_text((MAPS / "room-32-32-4.map").read_text())
    toml = tmp_path / "rooms.toml"
    toml.write_text(
        'map = "rooms.map"\nstart = [21.5, 17.5]\ntarget = [9.5, 31.5]\nencoding = "waypoints"\n'
        "waypoints = 4\n[danger]\nbeta = 2.0\n"
        "[[danger.sources]]\nat = [15.0, 25.0]\nd_min = 1.0\nd_max = 4.0\n"
    )
    problem = pathbench.load_problem(str(toml))
    assert problem.world.bounds == (0.0, 0.0, 32.0, 32.0)
    assert len(problem.world.sources.positions) == 1 and problem.n_var == 8
    toml.write_text('map = "gone.map"\nstart = [1.0, 1.0]\ntarget = [2.0, 2.0]\n')
    with pytest.raises(pathbench.ValidationError, match="rooms.toml: map: 'gone.map' not found"):
        pathbench.load_problem(str(toml))


def test_the_command_line_validates_maps_and_scen_pairs(capsys):
    from pathbench.cli import main

    assert main(["validate", str(MAPS / "room-32-32-4-random-1.scen"), "--pair", "3"]) == 0
    assert "valid scenario 'room-32-32-4-random-1-3'" in capsys.readouterr().out
    assert main(["validate", str(MAPS / "room-32-32-4.map")]) == 0
    assert "valid map (32 x 32 cells of side 1, 342 blocked)" in capsys.readouterr().out
    assert main(["validate", str(MAPS / "room-32-32-4-random-1.scen")]) == 1
    assert "choose one with pair=K" in capsys.readouterr().err


def test_the_paper_encoding_on_a_map_counts_map_cells_and_the_outside_as_occupied(tmp_path):
    """Lines encoding over a map: cr = 0 implies an exactly free path (map cells and the
    outside of the map both occupy grid cells)."""
    rows = ["." * 20] * 20
    rows[8] = "." * 8 + "@@@@" + "." * 8  # a block in file rows 8..11, columns 8..11
    rows[9] = rows[10] = rows[11] = rows[8]
    (tmp_path / "block.map").write_text(
        "type octile\nheight 20\nwidth 20\nmap\n" + "\n".join(rows) + "\n"
    )
    (tmp_path / "block.toml").write_text(
        'map = "block.map"\nstart = [1.5, 10.0]\ntarget = [18.5, 10.0]\nencoding = "lines"\n'
        "[grid]\nlines = 9\nrows = 40\ny_bounds = [-12.0, 12.0]\n"
    )
    problem = pathbench.load_problem(str(tmp_path / "block.toml"))
    assert problem.encoding == "lines" and problem.world.bounds == (0.0, 0.0, 20.0, 20.0)
    rng = np.random.default_rng(5)
    X = rng.uniform(-12.0, 12.0, (4000, problem.m))
    ev = problem.evaluate(X)
    assert ev.feasible.any()
    assert problem.exact_check(X[ev.feasible]).all()
    # Straight through the block is blocked both ways.
    straight = np.zeros((1, problem.m))
    assert not problem.evaluate(straight).feasible[0] and not problem.exact_check(straight)[0]


def test_scenario_bounds_must_contain_start_and_target(tmp_path):
    toml = tmp_path / "b.toml"
    toml.write_text(
        "start = [0.0, 0.0]\ntarget = [10.0, 0.0]\nbounds = [0.0, -5.0, 8.0, 5.0]\n"
        'encoding = "waypoints"\n'
    )
    with pytest.raises(pathbench.ValidationError, match=r"target: \[10.0, 0.0\] lies outside"):
        pathbench.load_problem(str(toml))
    toml.write_text("start = [0.0, 0.0]\ntarget = [10.0, 0.0]\nbounds = [0.0, -5.0, 10.0]\n")
    with pytest.raises(pathbench.ValidationError, match=r"bounds: must be \[xmin, ymin"):
        pathbench.load_problem(str(toml))


# -- every bundled file against the README's table -------------------------------------------

#: Each Moving AI map of the samples and the pairs of its "random-1" scenario (README table).
SCEN_PAIRS = {
    "empty-32-32": 512,
    "random-32-32-10": 461,
    "room-32-32-4": 341,
    "maze-32-32-4": 395,
    "warehouse-10-20-10-2-1": 1000,
    "Boston_0_256": 1000,
    "den312d": 1000,
}


def _readme_rows() -> dict[str, int]:
    """``{file name: bytes}`` of the README's table."""
    rows = {}
    for line in (MAPS / "README.md").read_text(encoding="utf-8").splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) > 2 and cells[0].startswith("`") and cells[1].replace(",", "").isdigit():
            rows[cells[0].strip("`")] = int(cells[1].replace(",", ""))
    return rows


def test_the_readme_lists_every_bundled_map_file_with_its_size():
    """The README's table and the folder hold the same 18 files, of the sizes the table gives."""
    rows = _readme_rows()
    files = {p.name: p.stat().st_size for p in MAPS.iterdir() if p.name != "README.md"}
    assert len(files) == 18
    assert rows == files
    assert sum(files.values()) == 820751


@pytest.mark.parametrize("stem", sorted(SCEN_PAIRS))
def test_each_scenario_names_its_map_and_every_pair_is_on_free_cells(stem):
    """Every line of a bundled .scen file names its map, and its start and goal are passable."""
    scen = MAPS / f"{stem}-random-1.scen"
    count = mapfiles.scen_pair_count(scen)
    assert count == SCEN_PAIRS[stem]
    raster = mapfiles.read_map(MAPS / f"{stem}.map")
    rows, cols = raster.shape
    points = []
    for k in range(count):
        pair = mapfiles.read_scen_pair(scen, k)
        assert pair.map_path.name == f"{stem}.map"
        points += [pair.start, pair.goal]
    points = np.array(points)
    # Cell centres: column floor(x), raster row floor(y) (row 0 the bottom).
    c, r = np.floor(points[:, 0]).astype(int), np.floor(points[:, 1]).astype(int)
    assert ((0 <= c) & (c < cols) & (0 <= r) & (r < rows)).all()
    assert not raster.occupied[r, c].any()


def _octile(free: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> float:
    """Octile distance by Dijkstra (diagonals only past two free sides), from the rules alone."""
    import heapq

    rows, cols = free.shape
    best = {start: 0.0}
    heap = [(0.0, start)]
    while heap:
        d, (r, c) = heapq.heappop(heap)
        if (r, c) == goal:
            return d
        if d > best[(r, c)]:
            continue
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                nr, nc = r + dr, c + dc
                if (dr, dc) == (0, 0) or not (0 <= nr < rows and 0 <= nc < cols):
                    continue
                if not free[nr, nc] or (dr and dc and not (free[r + dr, c] and free[r, c + dc])):
                    continue
                nd = d + (2**0.5 if dr and dc else 1.0)
                if nd < best.get((nr, nc), np.inf):
                    best[(nr, nc)] = nd
                    heapq.heappush(heap, (nd, (nr, nc)))
    return np.inf


@pytest.mark.parametrize(
    "stem",
    [
        "empty-32-32",
        "random-32-32-10",
        "room-32-32-4",
        "maze-32-32-4",
        "warehouse-10-20-10-2-1",
        "den312d",
    ],
)
def test_scenario_optimal_lengths_are_octile_distances_on_the_map(stem):
    """The last column of a .scen line is the octile distance between its cells (three lines)."""
    scen = MAPS / f"{stem}-random-1.scen"
    free = ~mapfiles.read_map(MAPS / f"{stem}.map").occupied
    for k in (0, SCEN_PAIRS[stem] // 2, SCEN_PAIRS[stem] - 1):
        pair = mapfiles.read_scen_pair(scen, k)
        cell = {name: (int(y), int(x)) for name, (x, y) in (("s", pair.start), ("g", pair.goal))}
        assert _octile(free, cell["s"], cell["g"]) == pytest.approx(pair.optimal_length, abs=1e-6)


def test_willow_grey_walls_are_unknown_and_blocked_by_default():
    """Willow's mid-grey walls fall between its thresholds (unknown): blocked by default, open
    with unknown = "free", where only its 544 darkest pixels stay blocked."""
    pixels, maxval = mapfiles.read_pgm(MAPS / "willow-2010-02-18-0.10.pgm")
    assert pixels.shape == (608, 566) and maxval == 255 and len(np.unique(pixels)) == 150
    grey = (pixels >= 90) & (pixels <= 204)
    assert int(grey.sum()) == 9851 and int((pixels == 205).sum()) == 224526
    blocked = mapfiles.read_map(MAPS / "willow-2010-02-18-0.10.yaml")
    assert blocked.shape == (608, 566) and blocked.origin == (0.0, 0.0)
    assert blocked.resolution == pytest.approx(0.1)
    assert int((~blocked.occupied).sum()) == 109207  # pixels 206 .. 255
    # Image row 0 is the top: the raster's rows run the other way.
    assert np.array_equal(blocked.occupied[::-1][grey], np.ones(int(grey.sum()), bool))
    opened = mapfiles.read_map(MAPS / "willow-2010-02-18-0.10.yaml", unknown="free")
    assert int(opened.occupied.sum()) == 544
    assert not opened.occupied[::-1][grey].any()


def test_the_command_line_draws_a_bare_map(tmp_path, capsys):
    """``pathbench show`` on a map without start and target draws its raster and exits 0."""
    from pathbench.cli import main

    out = tmp_path / "den.png"
    assert main(["show", str(MAPS / "den312d.map"), "--out", str(out)]) == 0
    assert "valid map (65 x 81 cells of side 1, 2820 blocked)" in capsys.readouterr().out
    assert out.stat().st_size > 1000


#: The maps of studies/maps.toml in the order of its seeded rule, with the sources' radii.
STUDY_MAPS = (
    ("empty-32-32", 1.0, 3.0),
    ("random-32-32-10", 1.0, 3.0),
    ("room-32-32-4", 1.0, 3.0),
    ("maze-32-32-4", 1.0, 3.0),
    ("warehouse-10-20-10-2-1", 1.0, 3.0),
    ("den312d", 1.0, 3.0),
    ("Boston_0_256", 1.0, 3.0),
    ("house", 0.25, 0.75),
    ("willow-2010-02-18-0.10", 0.5, 1.5),
)


@pytest.mark.parametrize("index", range(1, len(STUDY_MAPS) + 1))
def test_study_map_sources_follow_the_stated_seeded_rule(index):
    """The sources listed in studies/maps/<map>.toml are those the rule of studies/maps.toml
    draws: default_rng(4000 + i) picks six free cells, without replacement, among those (in
    row-major raster order) whose centre is more than d_max from S and T."""
    import math
    import tomllib

    stem, d_min, d_max = STUDY_MAPS[index - 1]
    root = Path(__file__).resolve().parents[1] / "studies" / "maps"  # the repository's
    data = tomllib.loads((root / f"{stem}.toml").read_text(encoding="utf-8"))
    problem = pathbench.load_problem(str(root / f"{stem}.toml"))
    raster = problem.world.raster
    start, target = data["start"], data["target"]
    if (MAPS / f"{stem}-random-1.scen").is_file():
        scen = MAPS / f"{stem}-random-1.scen"
        best = max(range(30), key=lambda k: mapfiles.read_scen_pair(scen, k).optimal_length)
        chosen = mapfiles.read_scen_pair(scen, best)
        assert [chosen.start, chosen.goal] == [tuple(start), tuple(target)]
    cells = []
    rows, cols = raster.shape
    for r in range(rows):
        for c in range(cols):
            if raster.occupied[r, c]:
                continue
            x = raster.origin[0] + (c + 0.5) * raster.resolution
            y = raster.origin[1] + (r + 0.5) * raster.resolution
            if min(math.dist((x, y), start), math.dist((x, y), target)) > d_max:
                cells.append((x, y))
    picks = sorted(np.random.default_rng(4000 + index).choice(len(cells), 6, replace=False))
    sources = data["danger"]["sources"]
    expected = np.array([cells[i] for i in picks])
    assert np.allclose(np.array([s["at"] for s in sources]), expected, rtol=0, atol=1e-6)
    assert {(s["d_min"], s["d_max"]) for s in sources} == {(d_min, d_max)}
