"""The depth-perception bench (seqspa.bench.depth_perception): its statistics and tables."""

from __future__ import annotations

import math

import pytest

from seqspa.bench.depth_perception import summarize, tables


def _row(obj: str, condition: int, position: list[float], lost: int, success: bool) -> dict:
    return {
        "object": obj,
        "condition": condition,
        "trial": 0,
        "method": "full",
        "target_symmetry": 2,
        "frames": 10,
        "lost_frames": lost,
        "approach_frames": 4,
        "close_frames": 2,
        "approach_lost": lost,
        "close_lost": 0,
        "target_errors": {"position_mm": position, "yaw_deg": [1.0] * len(position)},
        "obstacles": {
            "static_0": {"kind": "static", "frames": 10, "position_mm": [], "yaw_deg": []},
            "belt_0": {"kind": "belt", "frames": 10, "position_mm": [2.0] * 5, "yaw_deg": [0.5] * 5},
        },
        "coasted": 0,
        "depth_success": success,
        "depth_failure": None if success else "missed",
        "truth_success": True,
        "truth_failure": None,
    }


def test_cells_pool_the_frames_of_their_episodes():
    rows = [_row("sugar_box", 1, [1.0, 3.0], 1, True), _row("sugar_box", 2, [2.0], 3, False)]
    summary = summarize(rows)
    cell = summary["objects"]["sugar_box"]
    assert cell["episodes"] == 2 and cell["frames"] == 20
    assert cell["position_mean_mm"] == pytest.approx(2.0)
    assert cell["lost_fraction"] == pytest.approx(0.2)
    assert cell["approach_lost_fraction"] == pytest.approx(0.5)
    assert cell["close_lost_fraction"] == 0.0
    assert (cell["depth_success"], cell["truth_success"]) == (0.5, 1.0)
    assert summary["obstacles"]["static"]["never_found"] == 2
    assert summary["obstacles"]["static"]["lost_fraction"] == 1.0
    assert math.isnan(summary["obstacles"]["static"]["position_mean_mm"])
    assert summary["obstacles"]["belt"]["lost_fraction"] == pytest.approx(0.5)
    text = tables(summary)
    assert "| sugar_box | 2 | 20 | 2.0 |" in text and "| static | 2 | 2 | 20 | 100 % | - |" in text
