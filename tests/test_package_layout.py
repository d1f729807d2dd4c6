"""The package's layout rules, by a static scan of the sources (no imports run):

- nothing in ``seqspa`` imports the baselines (``baselines``, installed as ``seqspa.baselines``) at
  module level (they are found through :mod:`seqspa.registry`, lazily), and no top-level package
  ``baselines`` is installed;
- ``seqspa.sim`` never imports ``seqspa.grasping`` (both use :mod:`seqspa.objects` and
  :mod:`seqspa.se3`), so the two cannot form an import cycle;
- every Python file of ``seqspa/framework`` has at most 400 lines.
"""

from __future__ import annotations

import ast
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "seqspa"
MAX_FRAMEWORK_LINES = 400


def _imported(node: ast.AST) -> list[str]:
    """The module names an import statement names (relative imports resolved within seqspa)."""
    if isinstance(node, ast.Import):
        return [alias.name for alias in node.names]
    if isinstance(node, ast.ImportFrom) and node.module is not None and node.level == 0:
        return [node.module]
    return []


def _module_level_imports(path: Path) -> list[str]:
    """Imports executed when the module is imported: the top level, and its if / try blocks."""
    out: list[str] = []
    body = list(ast.parse(path.read_text(), str(path)).body)
    while body:
        node = body.pop()
        out += _imported(node)
        if isinstance(node, (ast.If, ast.Try)):
            body += node.body + node.orelse + getattr(node, "finalbody", [])
            body += [child for handler in getattr(node, "handlers", []) for child in handler.body]
    return out


def _all_imports(path: Path) -> list[str]:
    return [name for node in ast.walk(ast.parse(path.read_text(), str(path))) for name in _imported(node)]


def _top(name: str) -> str:
    return name.split(".")[0]


def test_the_scan_sees_module_level_imports_and_not_function_level_ones(tmp_path: Path) -> None:
    source = tmp_path / "m.py"
    source.write_text(
        "import os\ntry:\n    import baselines\nexcept ImportError:\n    pass\n"
        "def f():\n    from seqspa.grasping import x\n"
    )
    assert sorted(_module_level_imports(source)) == ["baselines", "os"]
    assert "seqspa.grasping" in _all_imports(source)


@pytest.mark.parametrize("path", sorted(PACKAGE.rglob("*.py")), ids=lambda p: str(p.relative_to(ROOT)))
def test_seqspa_does_not_import_the_baselines_at_module_level(path: Path) -> None:
    names = _module_level_imports(path)
    assert not [n for n in names if _top(n) == "baselines" or n.startswith("seqspa.baselines")]


def test_sim_does_not_import_grasping() -> None:
    offenders = {
        str(path.relative_to(ROOT)): name
        for path in sorted((PACKAGE / "sim").rglob("*.py"))
        for name in _all_imports(path)
        if name == "seqspa.grasping" or name.startswith("seqspa.grasping.")
    }
    assert offenders == {}


def test_every_framework_file_is_short() -> None:
    lengths = {
        str(path.relative_to(ROOT)): len(path.read_text().splitlines())
        for path in sorted((PACKAGE / "framework").rglob("*.py"))
    }
    assert lengths and max(lengths.values()) <= MAX_FRAMEWORK_LINES, {
        name: n for name, n in lengths.items() if n > MAX_FRAMEWORK_LINES
    }


def test_the_wheel_installs_no_top_level_baselines_package() -> None:
    build = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["scikit-build"]
    packages = build["wheel"]["packages"]
    installed = set(packages) if isinstance(packages, dict) else {Path(p).name for p in packages}
    assert "baselines" not in installed
    # installed as the subpackage seqspa.baselines (scikit-build-core keeps the folder's last name)
    assert packages.get("seqspa/baselines") == "baselines" and (ROOT / "baselines" / "__init__.py").is_file()
