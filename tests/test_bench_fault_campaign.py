"""The fault campaign (seqspa.bench.fault_campaign, ``seqspa bench run --mode faults``): one campaign
per fault class on the same episodes, and the fault table with the collisions caused by a fault."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from seqspa.bench.campaign import EPISODES_FILE, CampaignError, read_episodes, row_key
from seqspa.bench.fault_campaign import (
    FAULT_CLASSES,
    FAULT_FILE,
    fault_report,
    fault_summary,
    is_fault_campaign,
    run_fault_campaign,
)
from seqspa.cli import main
from seqspa.framework import EpisodeSettings
from seqspa.framework.faults import FaultSettings

FAST = EpisodeSettings(charge_planning_time="fixed", time_limit_s=8.0)


def test_every_fault_class_injects_a_fault_but_clean():
    for name, faults in FAULT_CLASSES.items():
        assert faults.active == (name != "clean"), name


def test_the_cli_runs_each_class_on_the_same_episodes_and_reports_them(tmp_path: Path, capsys) -> None:
    out = tmp_path / "faults"
    argv = ["bench", "run", "--mode", "faults", "--faults", "occlusion,planner_raise", "--conditions", "1"]
    argv += ["--objects", "mustard_bottle", "--trials", "2", "--deterministic", "--executor", "serial"]
    assert main([*argv, "--time-limit", "8", "--no-progress", "--out", str(out)]) == 0
    assert is_fault_campaign(out)
    rows = {
        name: read_episodes(out / name / EPISODES_FILE) for name in ("clean", "occlusion", "planner_raise")
    }
    keys = {name: sorted((row_key(r), r["episode_seed"]) for r in group) for name, group in rows.items()}
    assert keys["clean"] == keys["occlusion"] == keys["planner_raise"] and len(keys["clean"]) == 2
    stored = json.loads((out / "occlusion" / "campaign.json").read_text())["settings"]["faults"]
    assert stored["occluded_stages"] == ["approach"]
    assert all(r["faults"] == {} for r in rows["clean"])
    assert all(r["faults"]["occluded"] > 0 for r in rows["occlusion"])
    capsys.readouterr()
    assert main(["bench", "report", str(out)]) == 0
    text = capsys.readouterr().out
    assert "| occlusion | 2 |" in text and "| planner_raise | 2 |" in text and "collisions" in text
    assert (out / "faults.md").read_text() == text
    summary = json.loads((out / "fault_summary.json").read_text())
    assert set(summary["classes"]) == {"clean", "occlusion", "planner_raise"}
    assert summary["classes"]["clean"]["change_vs_clean"] == 0.0
    raised = sum(r["faults"]["planner_failed"] for r in rows["planner_raise"])
    assert summary["classes"]["planner_raise"]["injected"]["planner_failed"] == raised


def _fake_class(out: Path, name: str, failures: list[str | None]) -> None:
    folder = out / name
    folder.mkdir(parents=True)
    rows = [
        {
            "condition": 1 + k % 2,
            "method": "full",
            "object_name": "mustard_bottle",
            "trial": k,
            "success": failure is None,
            "failure": failure,
            "grasp_time_s": 4.0 + k if failure is None else None,
            "faults": {} if name == "clean" else {"dropped": 3, "stale_stops": 1},
        }
        for k, failure in enumerate(failures)
    ]
    (folder / EPISODES_FILE).write_text("".join(json.dumps(r) + "\n" for r in rows))


def test_a_collision_counts_as_caused_by_the_fault_only_when_its_clean_twin_did_not_collide(
    tmp_path: Path,
) -> None:
    (tmp_path / FAULT_FILE).write_text(json.dumps({"classes": ["clean", "drop_all"]}))
    _fake_class(tmp_path, "clean", [None, "collision", None, "no_plan"])
    _fake_class(tmp_path, "drop_all", ["self_collision", "collision", None, None])
    summary = fault_summary(tmp_path)["classes"]
    assert summary["drop_all"]["collisions"] == 2 and summary["drop_all"]["collisions_caused"] == 1
    assert summary["clean"]["collisions_caused"] == 0  # against itself
    assert summary["drop_all"]["change_vs_clean"] == pytest.approx(0.0)
    assert summary["drop_all"]["injected"] == {"dropped": 12, "stale_stops": 4}
    assert summary["drop_all"]["success_by_condition"] == {1: 0.5, 2: 0.5}
    low, high = summary["drop_all"]["success_ci95"]
    assert 0.0 < low < 0.5 < high < 1.0
    text = fault_report(tmp_path)
    assert "| drop_all | 4 | 50.0 [" in text and "| 2 (1) | 4 |" in text


def test_bad_fault_campaigns_are_clear_errors(tmp_path: Path) -> None:
    with pytest.raises(CampaignError, match="unknown"):
        run_fault_campaign(tmp_path / "a", classes=["sunspots"])
    faulty = EpisodeSettings(faults=FaultSettings(outlier_probability=0.1))
    with pytest.raises(CampaignError, match="must be off"):
        run_fault_campaign(tmp_path / "b", settings=faulty)
    with pytest.raises(CampaignError, match="no such file"):
        fault_summary(tmp_path)
    (tmp_path / FAULT_FILE).write_text(json.dumps({"classes": ["clean"]}))
    with pytest.raises(CampaignError, match="no episodes yet"):
        fault_summary(tmp_path)
