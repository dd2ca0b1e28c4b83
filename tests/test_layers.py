"""The layer rules of DESIGN.md: the engine never imports the domain, the library
never prints or exits (only the CLI talks to the user), the validator uses only
the standard library, and inside the domain the arrows run downward only:
cli -> server -> execution -> planning -> timelines; everything may use
scenario; nothing but cli and bench uses validate."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
DOMAIN = SRC / "domain"


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
    return names


def _module_name(path: Path) -> str:
    """``src/domain/planning/model.py`` -> ``domain.planning.model`` (a package: its name)."""
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _resolved_imports(path: Path) -> set[str]:
    """Every module ``path`` imports (anywhere, lazy imports included), as absolute
    dotted names; ``from X import name`` also counts ``X.name`` (it may be a module)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            found.add(module)
            found |= {f"{module}.{a.name}" for a in node.names}
    return found


def _domain_modules() -> dict[str, set[str]]:
    """Each module of ``domain`` -> the ``domain`` modules it imports."""
    return {
        _module_name(path): {m for m in _resolved_imports(path) if m.split(".")[0] == "domain"}
        for path in sorted(DOMAIN.rglob("*.py"))
    }


def _within(module: str, wing: str) -> bool:
    return module == wing or module.startswith(wing + ".")


def _offences(wing: str, forbidden: tuple[str, ...]) -> list[str]:
    return [
        f"{module} imports {target}"
        for module, targets in _domain_modules().items()
        if _within(module, wing)
        for target in sorted(targets)
        if any(_within(target, f) for f in forbidden)
    ]


def test_engine_never_imports_domain() -> None:
    for path in (SRC / "timelines").glob("*.py"):
        assert "domain" not in _imports(path), path.name
    code = "import sys, timelines; print(any(m.split('.')[0] == 'domain' for m in sys.modules))"
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env={"PYTHONPATH": str(SRC)},
        check=True,
    )
    assert out.stdout.strip() == "False"


def test_library_never_prints_or_exits() -> None:
    paths = [*(SRC / "timelines").rglob("*.py"), *DOMAIN.rglob("*.py")]
    assert any(p.parent.name == "planning" for p in paths)  # the walk reaches the wings
    for path in paths:
        if _within(_module_name(path), "domain.cli"):
            continue
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Call):
                f = node.func
                name = (
                    f.id
                    if isinstance(f, ast.Name)
                    else f.attr
                    if isinstance(f, ast.Attribute)
                    else ""
                )
                assert name not in ("print", "exit"), f"{path.name}:{node.lineno} calls {name}"


def test_validator_imports_only_the_standard_library() -> None:
    modules = sorted((DOMAIN / "validate").glob("*.py"))
    assert len(modules) > 1
    stdlib = set(sys.stdlib_module_names)
    for path in modules:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                for alias in node.names:
                    assert alias.name.split(".")[0] in stdlib, f"{path.name} imports {alias.name}"
            elif isinstance(node, ast.ImportFrom):
                where = f"{path.name}:{node.lineno}"
                if node.level == 0:
                    top = (node.module or "").split(".")[0]
                    assert top in stdlib, f"{where} imports {node.module}"
                else:
                    # `from .x import y` stays inside domain.validate; `..` would leave it
                    assert node.level == 1, f"{where} imports from outside domain.validate"


def test_validator_loads_nothing_but_the_standard_library() -> None:
    code = (
        "import sys; before = set(sys.modules); import domain.validate; "
        "print('\\n'.join(sorted(set(sys.modules) - before)))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env={"PYTHONPATH": str(SRC)},
        check=True,
    )
    loaded = out.stdout.split()
    assert "domain.validate.check" in loaded
    stdlib = set(sys.stdlib_module_names)
    strangers = [
        m
        for m in loaded
        if m != "domain" and not _within(m, "domain.validate") and m.split(".")[0] not in stdlib
    ]
    assert not strangers, strangers


def test_the_import_resolver_sees_the_domain() -> None:
    modules = _domain_modules()
    assert "domain.scenario" in modules["domain.planning.model"]
    assert "domain.planning.model" in modules["domain.planning.planner"]
    assert "domain.validate" in modules["domain.cli.plan"]
    # the commands' modules are imported by name, one per process (domain.cli.COMMANDS)
    assert "domain.cli.common" in modules["domain.cli"]


def test_planning_never_imports_execution_server_or_cli() -> None:
    forbidden = ("domain.execution", "domain.server", "domain.cli")
    assert not _offences("domain.planning", forbidden)


def test_execution_never_imports_server_or_cli() -> None:
    assert not _offences("domain.execution", ("domain.server", "domain.cli"))


def test_server_never_imports_cli() -> None:
    assert not _offences("domain.server", ("domain.cli",))


def test_scenario_imports_nothing_else_of_the_domain() -> None:
    others = tuple(
        m for m in _domain_modules() if m.count(".") == 1 and not _within(m, "domain.scenario")
    )
    assert {"domain.planning", "domain.outputs", "domain.cli"} <= set(others)
    assert not _offences("domain.scenario", others)


def test_outputs_never_import_cli() -> None:
    assert not _offences("domain.outputs", ("domain.cli",))


def test_only_cli_and_bench_use_the_validator() -> None:
    offences = [
        f"{module} imports {target}"
        for module, targets in _domain_modules().items()
        if not any(_within(module, w) for w in ("domain.validate", "domain.cli", "domain.bench"))
        for target in sorted(targets)
        if _within(target, "domain.validate")
    ]
    assert not offences


def test_peers_never_import_execution_server_cli_or_validate() -> None:
    """Peers plan (beside ``planning``); whoever calls them validates their plans."""
    forbidden = ("domain.execution", "domain.server", "domain.cli", "domain.validate")
    assert "domain.outputs.pddl" in _domain_modules()["domain.peers.runner"]
    assert not _offences("domain.peers", forbidden)


def test_only_cli_uses_the_benchmark_runner() -> None:
    """The runner sits beside the CLI: it may use every wing, and only the CLI uses it."""
    assert "domain.bench" in _domain_modules()["domain.cli.bench"]
    offences = [
        f"{module} imports {target}"
        for module, targets in _domain_modules().items()
        if not any(_within(module, w) for w in ("domain.bench", "domain.cli"))
        for target in sorted(targets)
        if _within(target, "domain.bench")
    ]
    assert not offences
    assert not _offences("domain.bench", ("domain.cli",))
