"""Start-up (issue 11, part 4): a ``timelines`` process imports what its command needs.

Each check runs in a fresh interpreter (a subprocess), so that what this test
process has imported does not hide an import.  The heavy libraries stay
dependencies (the executive uses networkx, ``STN.apsp`` numpy, the server
pydantic); the commands below just do not import them.  ``benchmarks/startup.py``
measures the time.
"""

from __future__ import annotations

import itertools
import json
import math
import subprocess
import sys
from pathlib import Path

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from domain.cli import COMMANDS, build_parser
from domain.generate import generate
from domain.scenario import parse_scenario
from domain.scenario.corridors import (
    adjacency,
    all_pairs,
    chain_distance,
    chains,
    components,
    shortest_from,
)
from timelines import STN

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "examples" / "paper-day.json"

#: Never imported by the commands below: what start-up used to spend its time on.
HEAVY = ("numpy", "networkx", "pydantic", "pydantic_core")


def imported_by(code: str) -> set[str]:
    """The modules a fresh interpreter has imported after running ``code``."""
    script = f"{code}\nimport sys\nprint(' '.join(sorted(sys.modules)))"
    out = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, check=True, cwd=ROOT
    )
    return set(out.stdout.splitlines()[-1].split())


def running(*argv: str) -> str:
    """Code that runs ``timelines ARGV`` in-process, its output swallowed."""
    return (
        "import contextlib, io\n"
        "from domain.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):\n"
        f"    code = main({list(argv)!r})\n"
        "assert code in (0, 1), code\n"
    )


def heavy_in(modules: set[str]) -> list[str]:
    return sorted(m for m in modules if m.split(".")[0] in HEAVY)


def test_importing_the_cli_imports_no_command() -> None:
    modules = imported_by("import domain.cli")
    assert not heavy_in(modules)
    for wing in ("timelines", "domain.scenario", "domain.planning", "domain.validate"):
        assert wing not in modules, wing
    assert not [
        m for m in modules if m.startswith(("domain.server", "domain.execution", "domain.bench"))
    ]
    assert "importlib.metadata" not in modules  # --version looks the version up when asked
    command_modules = {f"domain.cli.{module}" for _, module, _ in COMMANDS}
    assert not modules & command_modules


@pytest.mark.parametrize("argv", [["--version"], ["--help"], ["plan", "--help"]])
def test_version_and_help_import_no_library(argv: list[str]) -> None:
    code = (
        "import contextlib, io\nfrom domain.cli import main\n"
        f"with contextlib.redirect_stdout(io.StringIO()):\n    assert main({argv!r}) == 0\n"
    )
    modules = imported_by(code)
    assert not heavy_in(modules)
    assert "domain.server" not in modules
    if argv[0] != "plan":  # plan --help imports plan's module, and so the planner
        assert "domain.scenario" not in modules and "timelines" not in modules


def test_plan_imports_neither_numpy_nor_networkx_nor_pydantic(tmp_path: Path) -> None:
    argv = ["plan", str(PAPER), "-o", str(tmp_path / "p.json"), "--optimise", "0"]
    modules = imported_by(running(*argv))
    assert "domain.planning.planner" in modules and "domain.validate" in modules
    assert not heavy_in(modules)
    assert not [
        m for m in modules if m.startswith(("domain.server", "domain.execution", "domain.bench"))
    ]
    assert "domain.cli.simulate" not in modules and "domain.cli.db" not in modules


def test_validate_imports_no_planner(tmp_path: Path) -> None:
    plan = tmp_path / "p.json"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "domain.cli",
            "plan",
            str(PAPER),
            "-o",
            str(plan),
            "--optimise",
            "0",
        ],
        capture_output=True,
        check=True,
    )
    modules = imported_by(running("validate", str(PAPER), str(plan)))
    assert not heavy_in(modules)
    assert "timelines" not in modules and "domain.planning" not in modules


def test_the_parser_names_every_command_as_its_module_does() -> None:
    """The help of ``COMMANDS`` is the one each command's module registers: the parser
    with only the names lists the commands exactly as the full one does."""
    assert build_parser(None).format_help() == build_parser().format_help()
    for name, _, _ in COMMANDS:
        assert build_parser(name).format_help() == build_parser().format_help()


def test_the_time_limit_still_excludes_the_imports(tmp_path: Path) -> None:
    """The command's module (and so the planner) is imported while the parser is
    built, before the clock starts: a limit far below the import time still plans."""
    code = running("plan", str(PAPER), "-o", str(tmp_path / "p.json"), "--time-limit", "0.3")
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=False
    )
    assert out.returncode == 0, out.stderr


# ---------------------------------------------------------------- numpy in the STN
def test_the_stn_takes_numpy_scalars_as_before() -> None:
    stn = STN()
    a, b = stn.add_timepoint(), stn.add_timepoint()
    stn.add_constraint(np.int64(a), np.int32(b), np.int64(2), np.float32(7.0))
    stn.add_constraint(a, b, np.float64(3.0), math.inf)
    assert stn.distance(a, b) == 7 and stn.distance(b, a) == -3
    with pytest.raises(TypeError, match="is not integral"):
        stn.add_constraint(a, b, np.float32(0.5), 9)
    with pytest.raises(ValueError, match="is NaN"):
        stn.add_constraint(a, b, 0, np.float64("nan"))
    with pytest.raises(TypeError, match="must be an int, got str"):
        stn.add_constraint(a, b, "1", 9)
    with pytest.raises(TypeError, match="must be a timepoint id"):
        stn.add_constraint(np.float64(1), b, 0, 9)
    assert isinstance(stn.apsp(), np.ndarray)


def test_the_stn_needs_numpy_only_for_apsp() -> None:
    code = (
        "import sys\nfrom timelines import STN\ns = STN(); a = s.add_timepoint()\n"
        "s.add_constraint(0, a, 1, 5.0)\nassert 'numpy' not in sys.modules\n"
        "d = s.apsp(); assert 'numpy' in sys.modules and d[0, a] == 5\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


# --------------------------------------------------- corridors without networkx
@st.composite
def floors(draw: st.DrawFn) -> tuple[list[str], list[tuple[str, str, float]]]:
    """A floor of up to 8 locations and random corridors (some twice, some of 0 m)."""
    n = draw(st.integers(1, 8))
    locations = [f"l{i}" for i in range(n)]
    lengths = st.one_of(
        st.sampled_from([0.0, 1.0, 0.1, 0.2, 0.3, 1e-9, 1e5]),
        st.floats(min_value=0, max_value=1e5),
        st.integers(0, 100),
    )
    pairs = st.tuples(st.sampled_from(locations), st.sampled_from(locations), lengths)
    corridors = draw(st.lists(pairs, max_size=16))
    return locations, [(a, b, m) for a, b, m in corridors if a != b]


def nx_floor(locations: list[str], corridors: list[tuple[str, str, float]]) -> nx.Graph:
    """The floor as a networkx graph (edge attribute ``meters``), as networkx builds it."""
    graph = nx.Graph()
    graph.add_nodes_from(locations)
    for a, b, m in corridors:
        graph.add_edge(a, b, meters=m)
    return graph


@settings(max_examples=300, deadline=None)
@given(floors())
def test_shortest_paths_and_parts_are_networkx_s(
    floor: tuple[list[str], list[tuple[str, str, float]]],
) -> None:
    locations, corridors = floor
    graph = nx_floor(locations, corridors)
    ours = adjacency(locations, corridors)
    for source in locations:
        theirs = nx.single_source_dijkstra_path_length(graph, source, weight="meters")
        mine = shortest_from(ours, source)
        assert mine == theirs
        assert all(type(mine[k]) is type(theirs[k]) for k in theirs)
    assert all_pairs(ours) == dict(nx.all_pairs_dijkstra_path_length(graph, weight="meters"))
    assert sorted(map(sorted, components(ours))) == sorted(
        map(sorted, nx.connected_components(graph))
    )


@st.composite
def chained_floors(draw: st.DrawFn) -> tuple[list[str], list[tuple[str, str, float]]]:
    """A floor made mostly of chains: random paths and rings (some sharing
    locations), a few cross corridors, float or whole lengths."""
    n = draw(st.integers(1, 14))
    locations = [f"l{i}" for i in range(n)]
    lengths = st.one_of(st.floats(min_value=0, max_value=1e3), st.integers(0, 50))
    corridors = []
    for _ in range(draw(st.integers(0, 3)) if n > 1 else 0):
        run = draw(st.lists(st.sampled_from(locations), min_size=2, max_size=n, unique=True))
        if draw(st.booleans()) and len(run) > 2:
            run.append(run[0])  # a ring
        corridors += [(a, b, draw(lengths)) for a, b in itertools.pairwise(run)]
    pairs = st.tuples(st.sampled_from(locations), st.sampled_from(locations), lengths)
    corridors += draw(st.lists(pairs, max_size=3))
    return locations, [(a, b, m) for a, b, m in corridors if a != b]


@settings(max_examples=300, deadline=None)
@given(chained_floors())
def test_distances_through_chain_ends_are_networkx_s(
    floor: tuple[list[str], list[tuple[str, str, float]]],
) -> None:
    """From inside a chain, the better of its two ends (or the way along it)
    is the shortest distance; sums in another order than a search's may
    differ in the last bits (exact with whole lengths)."""
    locations, corridors = floor
    graph = nx_floor(locations, corridors)
    ours = adjacency(locations, corridors)
    places = chains(ours)
    assert set(places) <= {v for v in locations if len(ours[v]) == 2}
    expected = dict(nx.all_pairs_dijkstra_path_length(graph, weight="meters"))
    for a, place in places.items():
        rows = (shortest_from(ours, place[0]), shortest_from(ours, place[2]))
        for b in locations:
            got = chain_distance(place, b, places.get(b), rows) if a != b else 0
            want = expected[a].get(b, math.inf)
            assert got == pytest.approx(want, rel=1e-12, abs=1e-9), (a, b)


@pytest.mark.parametrize("preset", ["paper", "s40", "s100"])
def test_travel_distances_are_networkx_s(preset: str) -> None:
    scenario = parse_scenario(generate(preset, 1))
    expected = dict(nx.all_pairs_dijkstra_path_length(scenario.corridor_graph(), weight="meters"))
    for a in scenario.locations:
        for b in scenario.locations:
            assert scenario.travel_distance(a, b) == expected[a].get(b, math.inf)
    cut = scenario.without_corridor(*scenario.distances[0][:2])
    expected = dict(nx.all_pairs_dijkstra_path_length(cut.corridor_graph(), weight="meters"))
    for a in cut.locations:
        for b in cut.locations:
            assert cut.travel_distance(a, b) == expected[a].get(b, math.inf)


def test_the_paper_day_loads_as_before() -> None:
    """A smoke test of the whole loader on the published day."""
    scenario = parse_scenario(json.loads(PAPER.read_text()))
    assert (
        scenario.name
        and scenario.robots
        and scenario.travel_distance(scenario.locations[0], scenario.locations[0]) == 0
    )
