"""Every command the README and the Makefile document runs as written from the checkout's root.

``python -m seqspa...`` from the root puts the source tree first on ``sys.path`` (it has no built
extension; :mod:`seqspa._checkout` finds the installed ``_core``), so each documented module is run
there in a subprocess with ``--help``, every documented ``seqspa`` subcommand likewise (as
``python -m seqspa``, the same ``seqspa.cli:main`` as the console script), and the campaign commands
once at a tiny size.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text()
MAKEFILE = (ROOT / "Makefile").read_text()


def _modules() -> list[str]:
    """Modules run with ``python -m`` in the README and with ``$(PY) -m`` in the Makefile."""
    found = re.findall(r"python -m ([A-Za-z_][\w.]*)", README)
    found += re.findall(r"\$\(PY\) -m (seqspa[\w.]*)", MAKEFILE)
    return sorted(set(found) - {"pip", "venv", "pytest"})


def _subcommands() -> list[tuple[str, ...]]:
    """``seqspa`` subcommands in the README (inline code and shell lines): their leading words."""
    lines = re.findall(r"`seqspa ([a-z][^`]*)`", README)
    for block in re.findall(r"^```(?:bash|sh|shell)\n(.*?)^```", README, flags=re.MULTILINE | re.DOTALL):
        lines += re.findall(r"^seqspa ([a-z].*)$", block, flags=re.MULTILINE)
    words = {tuple(w for w in line.split()[:2] if re.fullmatch(r"[a-z][a-z-]*", w)) for line in lines}
    return sorted(w for w in words if w)


def _run(*args: str, timeout: float = 120.0) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    return subprocess.run(
        [sys.executable, *args], cwd=ROOT, env=env, capture_output=True, text=True, timeout=timeout
    )


def test_the_documented_commands_are_found():
    modules, subcommands = _modules(), _subcommands()
    assert {"seqspa.bench.planner", "seqspa.bench.corpus", "baselines.compare"} <= set(modules)
    assert {("bench", "run"), ("bench", "report"), ("demo",)} <= set(subcommands)


@pytest.mark.parametrize("module", _modules())
def test_a_documented_module_runs_from_the_checkout_root(module: str):
    done = _run("-m", module, "--help")
    assert done.returncode == 0, done.stderr[-2000:]
    assert "usage:" in done.stdout


@pytest.mark.parametrize("words", _subcommands(), ids=" ".join)
def test_a_documented_seqspa_command_runs_from_the_checkout_root(words: tuple[str, ...]):
    done = _run("-m", "seqspa", *words, "--help")
    assert done.returncode == 0, done.stderr[-2000:]
    assert "usage: seqspa" in done.stdout


def test_a_tiny_campaign_runs_and_reports_from_the_checkout_root(tmp_path: Path):
    out = tmp_path / "campaign"
    run = _run(
        "-m", "seqspa", "bench", "run", "--conditions", "1", "--methods", "full",
        "--objects", "tomato_soup_can", "--trials", "1", "--seed", "0", "--out", str(out),
        "--executor", "serial", "--deterministic", "--time-limit", "3", "--no-progress",
        timeout=300.0,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr[-2000:]
    rows = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    assert len(rows) == 1 and rows[0]["method"] == "full"
    report = _run("-m", "seqspa", "bench", "report", str(out), timeout=300.0)
    assert report.returncode == 0, report.stderr[-2000:]
    assert "full" in report.stdout
