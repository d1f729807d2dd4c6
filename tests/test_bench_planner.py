"""The planner benchmark: the shipped request corpus as its main table, the synthetic scenes second."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

from seqspa.bench import planner as bench
from seqspa.bench.corpus import default_corpus
from seqspa.framework.requests import load_requests

FIELDS = (
    "corpus_requests",
    "corpus_request_success",
    "corpus_call_ms_median",
    "corpus_call_ms_p90",
    "corpus_slow_request_success",
    "corpus_ompl_request_success",
    "corpus_ompl_call_ms_median",
    "corpus_loop_request_ms_median",
    "false_feasible",
    "duration_ratio_to_toppra_median",
    "one_pregrasp_success",
    "one_pregrasp_success_by_obstacles",
)


def test_the_shipped_corpus_is_the_documented_one() -> None:
    requests, info = load_requests(default_corpus())
    assert len(requests) == 1432
    assert info["method"] == "full" and info["seed"] == 1 and info["trials"] == 4
    assert {r.condition for r in requests} == set(range(1, 8))
    assert {r.calls for r in requests} == {"all"}


def test_the_benchmark_replays_the_corpus_and_writes_every_field(tmp_path, capsys) -> None:
    out = tmp_path / "planner.json"
    argv = ["--corpus", "default", "--corpus-limit", "4", "--ompl-every", "4", "--scenes", "2"]
    assert bench.main([*argv, "--ompl-scenes", "0", "--reference-scenes", "0", "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    for name in FIELDS:
        assert name in result, name
    assert result["corpus_requests"] == 4 and result["corpus_ompl_requests"] == 1
    assert 0.0 <= result["corpus_request_success"] <= 1.0
    assert result["false_feasible"] == 0
    assert result["corpus_call_ms_median"] > 0.0
    assert result["corpus_loop_request_ms_median"] >= result["corpus_call_ms_median"]
    assert (
        math.isnan(result["duration_ratio_to_toppra_median"])
        or result["duration_ratio_to_toppra_median"] > 0.5
    )
    text = capsys.readouterr().out
    assert "request corpus" in text and "OMPL RRT-Connect + toppra" in text and "one-pregrasp" in text


def test_the_documented_python_m_commands_run_from_the_checkout_root() -> None:
    """``python -m seqspa...`` from the root imports the checkout's sources (sys.path[0] is the
    working directory), which carry no built extension: seqspa then takes the installed _core."""
    root = Path(__file__).resolve().parents[1]
    for module in ("seqspa.bench.planner", "seqspa.bench.corpus"):
        done = subprocess.run(
            [sys.executable, "-m", module, "--help"], cwd=root, capture_output=True, text=True, timeout=120
        )
        assert done.returncode == 0, done.stderr
        assert "usage" in done.stdout
