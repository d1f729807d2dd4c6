"""Physics evaluation (METHOD.md section 2.3): a floating gripper closing by friction, lifting, shaking."""

from __future__ import annotations

import numpy as np
import pytest
from grasping_helpers import top_down, ycb_mesh

from seqspa.generated_objects import generate_object
from seqspa.grasping.evaluation import EvaluationSettings, GraspEvaluator, evaluate_grasps
from seqspa.grasping.gripper import load_gripper
from seqspa.grasping.sampling import SamplingSettings, sample_antipodal
from seqspa.objects import load_mesh, object_from_mesh

QUICK = EvaluationSettings(n_trials=3, early_stop=False)


@pytest.fixture(scope="module")
def can():
    return generate_object("tomato_soup_can")


def test_a_centred_top_down_grasp_lifts_and_an_off_centre_one_misses(can):
    with GraspEvaluator(can, QUICK) as evaluator:
        assert evaluator.evaluate(top_down((0.0, 0.0, 0.02)), seed=0, index=0) == (3, 3)
        # Pads (22 mm wide) beside the can: the fingers close on air.
        assert evaluator.evaluate(top_down((0.055, 0.0, 0.02)), seed=0, index=1) == (0, 3)
        # Grasped by the rim only: it slips out during lift and shake.
        rim = top_down((0.0, 0.0, 0.0505 + 0.012))
        successes, _ = evaluator.evaluate(rim, seed=0, index=2)
        assert successes < 3


def test_friction_holds_the_object_not_a_constraint(can):
    """With frictionless pads the same centred grasp cannot lift the can."""
    slippery = EvaluationSettings(n_trials=2, early_stop=False, friction_range=(0.0, 0.0))
    with GraspEvaluator(can, slippery) as evaluator:
        assert evaluator.evaluate(top_down((0.0, 0.0, 0.02)), seed=0, index=0) == (0, 2)


def test_trials_are_seeded_per_candidate_so_order_chunks_and_workers_do_not_matter(can):
    """A candidate's noise depends on (seed, index) only: reordering, rechunking or the worker code
    path (run here in-process; the suite never spawns physics processes) gives the same counts."""
    from seqspa.grasping import evaluation

    candidates = sample_antipodal(can, SamplingSettings(n_surface_points=500, seed=2))
    poses, index = candidates.T_OG[:4], np.array([10, 11, 12, 13])
    settings = EvaluationSettings(n_trials=2, early_stop=False)
    serial = evaluate_grasps(can, poses, index, seed=5, settings=settings, chunk_size=2)
    reverse = evaluate_grasps(can, poses[::-1], index[::-1], seed=5, settings=settings, chunk_size=3)
    np.testing.assert_array_equal(serial, reverse[::-1])
    evaluation._worker_init(can, settings, str(load_gripper().urdf_path))
    try:
        worker = evaluation._worker_run((poses[2:], index[2:], 5, None))
    finally:
        evaluation._WORKER.close()
        evaluation._WORKER = None
    np.testing.assert_array_equal(worker, serial[2:])
    assert np.all(serial[:, 1] == 2)
    with pytest.raises(ValueError, match="indices"):
        evaluate_grasps(can, poses, index[:3], seed=5, settings=settings)


def test_early_stop_ends_a_candidate_that_can_no_longer_reach_the_minimum(can):
    settings = EvaluationSettings(n_trials=6, min_success=0.5, early_stop=True)
    with GraspEvaluator(can, settings) as evaluator:
        assert evaluator.evaluate(top_down((0.055, 0.0, 0.02)), seed=0, index=0) == (0, 4)


def test_physics_runs_on_real_scanned_and_open_meshes():
    real = load_mesh(ycb_mesh("tomato_soup_can"))
    holed = object_from_mesh(real.vertices, real.faces[::3].copy(), "holed_can", real.mass_kg)
    assert holed.inertia_source == "convex_hull"
    for obj in (real, holed):
        grasp = top_down((0.0, 0.0, 0.02))
        with GraspEvaluator(obj, EvaluationSettings(n_trials=2, early_stop=False)) as evaluator:
            assert evaluator.evaluate(grasp, seed=1, index=0) == (2, 2)


def test_a_grasps_result_does_not_depend_on_the_grasps_evaluated_before_it():
    """Three borderline grasps of the real YCB bleach scan (build seed 0: the 1- and 2-worker builds
    gave them different counts): before every trial started from a saved world with sorted contact
    pairs, the same grasp lifted 10 or 6 of its trials depending on the order."""
    obj = load_mesh(ycb_mesh("bleach_cleanser"), name="021_bleach_cleanser")
    candidates = sample_antipodal(obj, SamplingSettings(seed=0))
    borderline = [4118, 4857, 535]
    settings = EvaluationSettings()
    with GraspEvaluator(obj, settings) as forward:
        ahead = [forward.evaluate(candidates.T_OG[i], 0, i) for i in borderline]
    with GraspEvaluator(obj, settings) as backward:
        behind = [backward.evaluate(candidates.T_OG[i], 0, i) for i in reversed(borderline)][::-1]
    assert ahead == behind
    assert any(successes < trials for successes, trials in ahead)  # borderline indeed
