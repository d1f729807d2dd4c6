"""The shipped grasp databases: valid files whose top grasps lift the object under fresh noise.

Each database in ``assets/grasps/`` was built by ``seqspa grasps build <object> --seed 0 --workers 1
--candidates 150 --trials 20`` (a seeded random subset of 150 collision-free antipodal candidates, 20
noisy lifts each, success >= 0.5 kept; the settings and build time are in each file's metadata). The
build evaluates fewer candidates than METHOD.md's 800 to keep the build to ~5 min per object on one
core; the lift test itself is the full one. Here the 10 cluster representatives of each (k = 10,
seed 0) are re-evaluated with 10 lifts each under a noise seed the build never used (100 lifts per
object, a reduced count to fit the test budget; the benchmark runs 20 per representative), and must
succeed in >= 90% of them (the concave mug and bowl, held by a rim or a handle: >= 80 %, issue 20's
target).
"""

from __future__ import annotations

import numpy as np
import pytest

from seqspa.grasping import (
    CONCAVE_NAMES,
    SHIPPED_NAMES,
    EvaluationSettings,
    PregraspFilter,
    cluster_grasps,
    evaluate_grasps,
    load_database,
    load_gripper,
    load_object,
    load_pregrasps,
    shipped_database_path,
)

FRESH_SEED = 987_654


@pytest.mark.slow
@pytest.mark.parametrize("name", SHIPPED_NAMES)
def test_shipped_database_is_valid_and_its_representatives_lift_in_fresh_trials(name):
    gripper = load_gripper()
    db = load_database(shipped_database_path(name), gripper=gripper, object_name=name)
    obj = load_object(name)
    assert db.metadata["object"]["digest"] == obj.digest  # built on exactly the shipped mesh
    shape = db.metadata["object"].get("collision", {"shape": "convex_hull"})
    assert shape["shape"] == ("convex_parts" if name in CONCAVE_NAMES else "convex_hull")
    assert 100 <= len(db) <= 600
    assert db.metadata["settings"]["evaluation"]["n_trials"] == 20
    assert np.all(np.diff(db.success_rate) <= 0) and db.success_rate.min() >= 0.5
    assert np.all(db.trials == 20)
    clusters = cluster_grasps(db.T_OG, k=10, seed=0, success_rate=db.success_rate)
    assert clusters.k == 10 and np.all(clusters.size > 0)
    reps = clusters.representative
    results = evaluate_grasps(
        obj,
        db.T_OG[reps],
        reps,
        FRESH_SEED,
        EvaluationSettings(n_trials=10, early_stop=False),
        gripper=gripper,
    )
    success = results[:, 0].sum() / results[:, 1].sum()
    assert success >= (0.8 if name in CONCAVE_NAMES else 0.9), (
        f"{name}: representatives lifted in {success:.0%} of fresh trials: {results[:, 0]}"
    )


@pytest.mark.parametrize("name", ["mustard_bottle", *CONCAVE_NAMES])
def test_shipped_pregrasps_survive_an_empty_scene(robot, name):
    import seqspa

    obj = load_object(name)
    pregrasps = load_pregrasps(name)
    assert len(pregrasps) == 10
    T_WO = np.eye(4)
    T_WO[:3, 3] = (0.45, 0.0, -obj.bottom_z)
    result = PregraspFilter(pregrasps, obj=obj).filter_and_rank(
        T_WO, None, robot.fk(seqspa.HOME_Q), seqspa.HOME_Q, robot
    )
    assert len(result) >= 8, result.rejected
