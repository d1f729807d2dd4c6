"""The loop's behaviour, pinned: deterministic episodes give the recorded result rows, exactly.

``tests/data/deterministic_episodes.jsonl`` holds the rows (``EpisodeResult.to_dict()`` without the
measured planning wall times) that ``seqspa bench run --deterministic`` wrote for seven episodes
before the loop was split into its stages (issue 17): an evasion, an abort, emergency stops,
candidates rejected for their grasp stages, collisions and a knocked-over target, across the
``full``, ``one_grasp``, ``no_prediction``, ``constant_velocity``, ``ompl_toppra`` and ``pbvs`` methods
(``constant_velocity`` is what ``no_prediction`` planned to before issue 16). A change that
alters any number of them changes the loop's behaviour; if that is intended, regenerate the file
(``python tests/test_framework_deterministic.py --write``) and say so in the commit.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from seqspa.framework import EpisodeSettings, run_episode
from seqspa.sim.conditions import make_episode

ROWS = Path(__file__).parent / "data" / "deterministic_episodes.jsonl"
FIXED = EpisodeSettings(charge_planning_time="fixed")  # as `seqspa bench run --deterministic`
MEASURED = ("planning_times_s",)  # wall-clock fields: never reproducible


def _recorded() -> list[dict]:
    return [json.loads(line) for line in ROWS.read_text().splitlines() if line.strip()]


def _row(condition: int, object_name: str, episode_seed: int, method: str) -> dict:
    result = run_episode(make_episode(condition, object_name, episode_seed), method, settings=FIXED)
    row = json.loads(json.dumps(result.to_dict(), allow_nan=False))  # as episodes.jsonl holds it
    for key in MEASURED:
        del row[key]
    return row


@pytest.mark.parametrize(
    "recorded", _recorded(), ids=lambda r: f"{r['condition']}-{r['method']}-{r['object_name']}"
)
def test_a_deterministic_episode_gives_its_recorded_row(recorded: dict) -> None:
    row = _row(recorded["condition"], recorded["object_name"], recorded["episode_seed"], recorded["method"])
    row["episode_seed"] = recorded["episode_seed"]
    assert row == recorded


if __name__ == "__main__" and sys.argv[1:] == ["--write"]:
    rows = []
    for old in _recorded():
        new = _row(old["condition"], old["object_name"], old["episode_seed"], old["method"])
        rows.append({**new, "episode_seed": old["episode_seed"]})
    ROWS.write_text("".join(json.dumps(r, allow_nan=False) + "\n" for r in rows))
