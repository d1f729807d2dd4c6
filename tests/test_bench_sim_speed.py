"""seqspa.bench.sim_speed: two worker processes run the same episodes in turns."""

from __future__ import annotations

import json
from pathlib import Path

from seqspa.bench.sim_speed import main, speed_table


def test_a_checkout_against_itself_gives_the_same_simulated_time(tmp_path: Path, capsys) -> None:
    here = Path(__file__).resolve().parents[1]
    out = tmp_path / "speed.json"
    argv = ["--conditions", "1", "--objects", "sugar_box", "--baseline", str(here), "--json", str(out)]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "same simulated time and outcome in every episode: True" in printed
    result = json.loads(out.read_text())
    assert len(result["stats"]) == 2
    for label, stats in result["stats"].items():
        runs = result["runs"][label]
        assert stats["episodes"] == len(runs) == 1 and runs[0]["condition"] == 1
        assert stats["sim_s"] == runs[0]["sim_s"] > 0.0
        assert stats["speed"] == stats["sim_s"] / stats["wall_s"]
        assert stats["speed_per_cpu_s"] == stats["sim_s"] / stats["cpu_s"]
    assert speed_table(result["stats"]).splitlines()[2].startswith("| this checkout | 1 |")
