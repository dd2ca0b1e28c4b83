"""The layer rules of DESIGN.md: the engine never imports the domain, and the
library never prints or exits (only the CLI talks to the user)."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
    return names


def test_engine_never_imports_domain() -> None:
    for path in (SRC / "timelines").glob("*.py"):
        assert "domain" not in _imports(path), path.name
    code = "import sys, timelines; print(any(m.split('.')[0] == 'domain' for m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env={"PYTHONPATH": str(SRC)}, check=True)
    assert out.stdout.strip() == "False"


def test_library_never_prints_or_exits() -> None:
    for path in [*(SRC / "timelines").glob("*.py"), *(SRC / "domain").glob("*.py")]:
        if path.name == "cli.py":
            continue
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Call):
                f = node.func
                name = f.id if isinstance(f, ast.Name) else f.attr if isinstance(f, ast.Attribute) else ""
                assert name not in ("print", "exit"), f"{path.name}:{node.lineno} calls {name}"
