"""Grasp planning: object models, the physics-built grasp database, K-Means pregrasps, online ranking.

Offline, per object (METHOD.md sections 2-4)::

    obj = load_object("mustard_bottle")              # a registered object's model, or any mesh file
    db = build_database(obj, BuildSettings(seed=0))  # antipodal sampling + pybullet lifts, best 600
    save_database(db, "mustard_bottle.grasps.npz")
    clusters = cluster_grasps(db, k=10, seed=0)      # K-Means under the grasp distance
    pregrasps = make_pregrasps(db, clusters)         # backed off along -z_G, gripper open

User objects (:mod:`seqspa.object_registry`): ``register_object("my_mug", "my_mug.obj", "my_mug.grasps.npz")``
or ``register_folder(DIR)``; episodes and campaigns then take the name ``"my_mug"``.

Online, every replan (section 5)::

    grasp_filter = PregraspFilter(pregrasps, obj=obj)
    ranked = grasp_filter.filter_and_rank(T_WO, obstacles, ee_pose, q_seed, robot)
"""

from __future__ import annotations

from seqspa.generated_objects import generate_object
from seqspa.grasping.build import BuildSettings, build_database, checkpoint_path, rank_grasps
from seqspa.grasping.clustering import DEFAULT_CLUSTERS, GraspClusters, cluster_grasps, grasp_distance
from seqspa.grasping.database import (
    DATABASE_FORMAT,
    DATABASE_VERSION,
    DatabaseError,
    GraspDatabase,
    load_database,
    save_database,
)
from seqspa.grasping.diagnosis import GraspBuildError
from seqspa.grasping.evaluation import EvaluationSettings, GraspEvaluator, evaluate_grasps
from seqspa.grasping.filtering import (
    FilterSettings,
    PregraspFilter,
    RankedPregrasp,
    RankResult,
    predicted_target_pose,
)
from seqspa.grasping.gripper import GripperModel, load_gripper
from seqspa.grasping.pregrasp import (
    Pregrasp,
    PregraspSettings,
    load_pregrasps,
    make_pregrasps,
    object_database,
    shipped_database_path,
)
from seqspa.grasping.sampling import GraspCandidates, SamplingSettings, sample_antipodal
from seqspa.object_registry import (
    ObjectEntry,
    ObjectRegistryError,
    object_names,
    register_folder,
    register_object,
    validate_object,
)
from seqspa.objects import (
    CONCAVE_NAMES,
    OBJECT_NAMES,
    SHIPPED_NAMES,
    YCB_MASSES_KG,
    ObjectModel,
    load_mesh,
    load_object,
    object_from_mesh,
    objects_dir,
    write_object,
)

__all__ = [
    "DATABASE_FORMAT",
    "DATABASE_VERSION",
    "DEFAULT_CLUSTERS",
    "CONCAVE_NAMES",
    "OBJECT_NAMES",
    "SHIPPED_NAMES",
    "YCB_MASSES_KG",
    "BuildSettings",
    "DatabaseError",
    "EvaluationSettings",
    "FilterSettings",
    "GraspBuildError",
    "GraspCandidates",
    "GraspClusters",
    "GraspDatabase",
    "GraspEvaluator",
    "GripperModel",
    "ObjectEntry",
    "ObjectModel",
    "ObjectRegistryError",
    "Pregrasp",
    "PregraspFilter",
    "PregraspSettings",
    "RankResult",
    "RankedPregrasp",
    "SamplingSettings",
    "build_database",
    "checkpoint_path",
    "cluster_grasps",
    "evaluate_grasps",
    "generate_object",
    "grasp_distance",
    "load_database",
    "load_gripper",
    "load_mesh",
    "load_object",
    "load_pregrasps",
    "make_pregrasps",
    "object_database",
    "object_from_mesh",
    "object_names",
    "objects_dir",
    "predicted_target_pose",
    "rank_grasps",
    "register_folder",
    "register_object",
    "sample_antipodal",
    "save_database",
    "shipped_database_path",
    "validate_object",
    "write_object",
]
