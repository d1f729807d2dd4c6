"""Campaigns: every (condition, method, object, trial) episode, in parallel, resumable, as JSON lines.

``run_campaign(conditions, methods, objects, trials, seed, out_dir)`` (CLI: ``seqspa bench run``) runs
one episode per key (condition, method, object, trial) and appends one row per finished episode to
``out_dir/episodes.jsonl``: :meth:`EpisodeResult.to_dict` plus ``trial``, ``episode_seed``,
``wall_time_s`` and ``cpu_time_s`` (the worker's wall and CPU time of the episode, s; the CPU time
hardly depends on the load of the machine). The campaign's parameters are stored in
``out_dir/campaign.json``; ``seqspa bench report`` (:mod:`seqspa.bench.report`) turns the rows into
Table 1.

Common random numbers: the episode seed depends only on (seed, condition, object, trial)
(:func:`episode_seed`), never on the method, so every method sees the same episode (world and camera
noise) for the same key.

Data safety:

- Only the parent process writes rows: workers return each row as JSON text, the parent appends it
  as one line with a single ``write`` followed by ``fsync``. A row is committed when its newline is on
  disk; nothing is pickled to disk. A lock file (``.campaign.lock``, ``flock``) keeps a second runner
  out of the same folder.
- Resume: finished keys found in ``episodes.jsonl`` are skipped. A last line without its newline
  (the runner was killed mid-write) is dropped from the file, with a warning, and its episode rerun;
  any other unreadable line, or a duplicated key, is a :class:`CampaignError` naming file and line.
- An episode that raises becomes a row with ``failure = "error"`` and the message in ``detail`` (and
  ``error_traceback``); it does not stop the campaign. A resumed campaign does not rerun error rows
  (delete those lines to retry them).
- A worker process that dies (killed, out of memory) breaks the process pool: the rows already
  written stay, the pool is restarted and the unfinished episodes resubmitted, at most
  :data:`seqspa.bench.executors.MAX_POOL_RESTARTS` times, after which a :class:`CampaignError` asks
  for a rerun (which resumes).

Resuming with other parameters: the seed, the :class:`EpisodeSettings` and the configuration of every
method already in the campaign must be the same as in ``campaign.json`` (else :class:`CampaignError`;
a field that the code gained or lost since, with its default, is only logged). Nothing checks that
the *code* is the same: resume a campaign with the version of seqspa that began it.
The campaign may be *extended* (more trials; added conditions, methods or objects): the episode seeds
of the existing keys do not change, so the old rows stay valid, and ``campaign.json`` is updated to the
union. It may not shrink (a rerun with fewer trials, conditions, methods or objects is refused: the
folder would hold rows outside its stated campaign).

Objects: names or paths resolve through :mod:`seqspa.object_registry`; ``campaign.json`` records
each object's entry (``object_entries``: paths, units, mass, friction and the sha256 of its mesh,
database and URDF), and every task carries its object's entry, so that worker processes and Ray
workers register the same files (they must see them at the same paths). A resume whose object
differs in what an episode simulates (a rebuilt database, an edited mesh, another mass) is refused;
the same files at another path are only logged.

Executors (:mod:`seqspa.bench.executors`): ``"process"`` (default; local processes, ``spawn``
context: pybullet clients must not be forked; ``workers`` defaults to ``os.cpu_count()``),
``"serial"`` (in this process) and ``"ray"`` (``pip install 'seqspa[ray]'``; a local Ray instance
with ``num_cpus=workers`` unless ``ray_address`` names a cluster, whose workers must be able to
import seqspa). With ``charge_planning_time="measured"`` (the default) planning wall time is charged
to the simulated clock, so results depend on the load of the machine: several workers per core slow
every planner down. Use ``"fixed"`` for reproducible rows.
"""

from __future__ import annotations

import contextlib
import datetime
import json
import logging
import os
import sys
import time
import zlib
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from seqspa.bench.campaign_rows import ERROR_FAILURE, CampaignError, jsonable
from seqspa.bench.executors import processes, ray_tasks, serial
from seqspa.framework import EpisodeSettings, MethodConfig, get_method
from seqspa.object_entry import ObjectEntry, changed_fields
from seqspa.object_registry import object_entry, resolve_objects, validate_object
from seqspa.objects import OBJECT_NAMES
from seqspa.sim.belt_pose import BeltPose
from seqspa.sim.conditions import BELT_LENGTH_M, BELT_WIDTH_M, CONDITIONS, LINEAR_RADIUS_M

_LOG = logging.getLogger("seqspa")

__all__ = [
    "CAMPAIGN_FILE",
    "EPISODES_FILE",
    "ERROR_FAILURE",
    "EXECUTORS",
    "CampaignError",
    "CampaignSummary",
    "EpisodeKey",
    "campaign_keys",
    "episode_seed",
    "read_campaign",
    "read_episodes",
    "run_campaign",
]

EPISODES_FILE = "episodes.jsonl"
CAMPAIGN_FILE = "campaign.json"
LOCK_FILE = ".campaign.lock"
CAMPAIGN_FORMAT = "seqspa-campaign"
CAMPAIGN_VERSION = 1
EXECUTORS = ("process", "serial", "ray")
ROW_KEYS = ("condition", "method", "object_name", "trial", "success", "failure")
"""Keys every row must carry."""
_SEED_SALT = 61213  # keeps campaign seeds apart from other seeded streams of the project
_EXTENSIBLE = ("conditions", "methods", "objects")


class EpisodeKey(NamedTuple):
    """What identifies one episode of a campaign."""

    condition: int
    method: str
    object_name: str
    trial: int


@dataclass(frozen=True)
class CampaignSummary:
    """What one :func:`run_campaign` call did.

    Attributes:
        out_dir: the campaign folder.
        n_episodes: episodes of the campaign (all keys).
        n_skipped: episodes already in ``episodes.jsonl`` when this call started.
        n_run: episodes run (and written) by this call.
        n_errors: episodes of this call that raised (rows with failure ``"error"``).
        n_success: successful episodes of this call.
        wall_time_s: wall time of this call, s.
    """

    out_dir: Path
    n_episodes: int
    n_skipped: int
    n_run: int
    n_errors: int
    n_success: int
    wall_time_s: float


def episode_seed(seed: int, condition: int, object_name: str, trial: int) -> int:
    """The episode seed of one key, in [0, 2^31): the same for every method (common random numbers)."""
    words = [_SEED_SALT, int(seed), int(condition), zlib.crc32(object_name.encode()), int(trial)]
    state = np.random.SeedSequence(words).generate_state(1, dtype=np.uint32)
    return int(state[0]) & 0x7FFFFFFF


def campaign_keys(
    conditions: Sequence[int], methods: Sequence[str], objects: Sequence[str], trials: int
) -> list[EpisodeKey]:
    """All keys in run order: trial-major, so an interrupted campaign is balanced across methods."""
    return [
        EpisodeKey(condition, method, object_name, trial)
        for trial in range(trials)
        for condition in conditions
        for object_name in objects
        for method in methods
    ]


# -- reading ----------------------------------------------------------------------------------------


def read_episodes(path: str | Path, repair: bool = False) -> list[dict[str, Any]]:
    """The rows of an ``episodes.jsonl`` file, in file order.

    Args:
        path: the file.
        repair: drop a truncated last line (no newline) from the file itself (else it is only
            skipped).

    Raises:
        CampaignError: a line (other than a truncated last one) that is not a JSON object with the
            keys :data:`ROW_KEYS`, or two rows with the same key; the message names file and line.
    """
    path = Path(path)
    data = path.read_bytes()
    lines = data.split(b"\n")
    tail = lines.pop()  # b"" when the file ends with a newline, else a truncated row
    rows: list[dict[str, Any]] = []
    seen: dict[EpisodeKey, int] = {}
    for number, raw in enumerate(lines, start=1):
        if not raw.strip():
            continue
        try:
            row = json.loads(raw)
        except (UnicodeDecodeError, json.JSONDecodeError) as error:
            raise CampaignError(
                f"{path}:{number}: corrupt row (not JSON: {error}); fix or delete that line"
            ) from None
        if not isinstance(row, dict) or any(key not in row for key in ROW_KEYS):
            missing = [key for key in ROW_KEYS if not isinstance(row, dict) or key not in row]
            raise CampaignError(f"{path}:{number}: corrupt row (missing {', '.join(missing)})")
        key = row_key(row)
        if key in seen:
            raise CampaignError(
                f"{path}:{number}: duplicate episode {tuple(key)} (first at line {seen[key]})"
            )
        seen[key] = number
        rows.append(row)
    if tail.strip():
        _LOG.warning(
            "%s: dropping a truncated last line (%d bytes, no newline); its episode will be rerun",
            path,
            len(tail),
        )
        if repair:
            with open(path, "r+b") as handle:
                handle.truncate(len(data) - len(tail))
                handle.flush()
                os.fsync(handle.fileno())
    elif tail:  # whitespace without a newline: harmless, but keep appends on a fresh line
        if repair:
            with open(path, "ab") as handle:
                handle.write(b"\n")
    return rows


def row_key(row: dict[str, Any]) -> EpisodeKey:
    """The key of a row."""
    return EpisodeKey(int(row["condition"]), str(row["method"]), str(row["object_name"]), int(row["trial"]))


def read_campaign(out_dir: str | Path) -> dict[str, Any] | None:
    """The parameters stored in ``out_dir/campaign.json`` (None when there is none).

    Raises:
        CampaignError: the file is not a seqspa campaign description.
    """
    path = Path(out_dir) / CAMPAIGN_FILE
    if not path.exists():
        return None
    try:
        stored = json.loads(path.read_text())
    except (UnicodeDecodeError, json.JSONDecodeError) as error:
        raise CampaignError(f"{path}: corrupt campaign description ({error})") from None
    if not isinstance(stored, dict) or stored.get("format") != CAMPAIGN_FORMAT:
        raise CampaignError(f"{path}: not a seqspa campaign description")
    return stored


# -- parameters -------------------------------------------------------------------------------------


def _method_name(method: str | MethodConfig) -> str:
    return method if isinstance(method, str) else str(method.name)


def _parameters(
    conditions: Sequence[int],
    methods: Sequence[str | MethodConfig],
    objects: Sequence[str],
    trials: int,
    seed: int,
    settings: EpisodeSettings,
) -> dict[str, Any]:
    """Validate the arguments and describe the campaign (the content of ``campaign.json``)."""
    conditions = [int(c) for c in conditions]
    for condition in conditions:
        if condition not in CONDITIONS:
            raise CampaignError(f"conditions: {condition} is not one of {CONDITIONS}")
    names = [_method_name(m) for m in methods]
    configs = {}
    for method, name in zip(methods, names, strict=True):
        try:
            configs[name] = jsonable(get_method(method))
        except ValueError as error:
            raise CampaignError(f"methods: {error}") from None
    entries = _object_entries(objects)
    objects = list(entries)
    for label, values in (("conditions", conditions), ("methods", names), ("objects", objects)):
        if not values:
            raise CampaignError(f"{label}: empty")
        if len(set(values)) != len(values):
            raise CampaignError(f"{label}: repeated entries in {values}")
    if int(trials) != trials or trials < 1:
        raise CampaignError(f"trials must be a positive integer, got {trials!r}")
    if int(seed) != seed or seed < 0:
        raise CampaignError(f"seed must be a non-negative integer, got {seed!r}")
    from seqspa import __version__

    return {
        "format": CAMPAIGN_FORMAT,
        "version": CAMPAIGN_VERSION,
        "seed": int(seed),
        "trials": int(trials),
        "conditions": conditions,
        "methods": names,
        "objects": objects,
        "object_entries": {name: entry.to_dict() for name, entry in entries.items()},
        "settings": jsonable(settings),
        "method_configs": configs,
        "seqspa_version": __version__,
        "created_utc": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
    }


def _object_entries(objects: Sequence[str]) -> dict[str, ObjectEntry]:
    """The registry's entries of the campaign's objects (names, or paths that register objects;
    ``"all"``: the shipped five); a user object is loaded once here, so that a bad one is an error now,
    not an error row per episode."""
    items = list(OBJECT_NAMES) if objects in ("all", ["all"], ("all",)) else [str(o) for o in objects]
    try:
        names = resolve_objects(items)
        entries = {name: object_entry(name) for name in names}
        for name, entry in entries.items():
            if not entry.shipped:
                validate_object(name)
    except (ValueError, FileNotFoundError) as error:
        raise CampaignError(f"objects: {error}") from None
    if len(entries) != len(names):
        raise CampaignError(f"objects: repeated entries in {names}")
    return entries


def _check_objects(stored: dict[str, Any], requested: dict[str, Any], path: Path, hint: str) -> None:
    """Refuse a resume whose objects differ from the campaign's in what an episode simulates (files'
    digests, units, mass, friction); files that moved are only logged."""
    for name, new in requested["object_entries"].items():
        old = stored.get("object_entries", {}).get(name)
        if old is None:
            continue
        changed = changed_fields(old, new)
        if changed:
            raise CampaignError(
                f"{path}: object {name!r} is not the campaign's any more "
                f"({', '.join(f'{k} {old.get(k)!r} -> {new.get(k)!r}' for k in changed)}); its rows would "
                f"mix two objects: restore its files, or {hint}"
            )
        moved = [k for k in ("mesh", "grasps", "urdf") if old.get(k) != new.get(k)]
        if moved:
            _LOG.warning("%s: object %r: the same files at another path (%s)", path, name, ", ".join(moved))


def _changed_fields(old: dict[str, Any], new: dict[str, Any], path: Path, what: str) -> list[str]:
    """Fields of both ``old`` and ``new`` whose values differ, and fields the code has lost since the
    campaign began (``lost <name>``: their meaning may have moved to another field, so the rows could
    mix two definitions); a field the code gained (a new setting at its default) is only logged."""
    added = sorted(set(new) - set(old))
    if added:
        _LOG.warning("%s: %s gained fields %s since the campaign began", path, what, added)
    lost = [f"lost {k}" for k in sorted(set(old) - set(new))]
    return sorted(k for k in set(old) & set(new) if old[k] != new[k]) + lost


def _merge(stored: dict[str, Any], requested: dict[str, Any], path: Path) -> dict[str, Any]:
    """The campaign after resuming ``stored`` with ``requested`` (an extension), else CampaignError."""
    hint = "use another --out folder for a different campaign"
    if stored.get("version") != CAMPAIGN_VERSION:
        raise CampaignError(f"{path}: campaign format version {stored.get('version')}, expected 1")
    if stored["seed"] != requested["seed"]:
        raise CampaignError(f"{path}: made with seed {stored['seed']}, not {requested['seed']}; {hint}")
    if stored.get("belt") != requested.get("belt"):
        raise CampaignError(
            f"{path}: made with belt {stored.get('belt')}, not {requested.get('belt')} "
            f"(None: the default); {hint}"
        )
    changed = _changed_fields(stored["settings"], requested["settings"], path, "episode settings")
    if changed:
        raise CampaignError(f"{path}: made with other episode settings ({', '.join(changed)}); {hint}")
    for name, config in requested["method_configs"].items():
        old = stored["method_configs"].get(name)
        changed = [] if old is None else _changed_fields(old, config, path, f"method {name!r}")
        if changed:
            raise CampaignError(
                f"{path}: method {name!r} was configured differently ({', '.join(changed)}); {hint}"
            )
    _check_objects(stored, requested, path, hint)
    for label in _EXTENSIBLE:
        missing = [v for v in stored[label] if v not in requested[label]]
        if missing:
            raise CampaignError(
                f"{path}: the campaign has {label} {missing} that this run leaves out (a resume may "
                f"extend a campaign, not shrink it); pass all of {stored[label]}, or {hint}"
            )
    if requested["trials"] < stored["trials"]:
        raise CampaignError(
            f"{path}: the campaign has {stored['trials']} trials, this run asks for {requested['trials']} "
            f"(a resume may extend a campaign, not shrink it)"
        )
    merged = dict(stored)
    for label in _EXTENSIBLE:
        merged[label] = stored[label] + [v for v in requested[label] if v not in stored[label]]
    merged["trials"] = requested["trials"]
    merged["method_configs"] = {**stored["method_configs"], **requested["method_configs"]}
    merged["object_entries"] = {**stored.get("object_entries", {}), **requested["object_entries"]}
    return merged


def _write_json_atomic(path: Path, content: dict[str, Any]) -> None:
    temporary = path.with_name(path.name + ".tmp")
    with open(temporary, "w") as handle:
        json.dump(content, handle, indent=2)
        handle.write("\n")
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(temporary, path)


@contextlib.contextmanager
def _locked(out_dir: Path) -> Iterator[None]:
    """Hold an exclusive ``flock`` on the folder's lock file (released when the process dies)."""
    try:
        import fcntl
    except ImportError:  # not POSIX: no lock
        yield
        return
    fd = os.open(out_dir / LOCK_FILE, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise CampaignError(f"{out_dir}: another campaign runner is writing to this folder") from None
        yield
    finally:
        os.close(fd)


# -- running ----------------------------------------------------------------------------------------


class _RowWriter:
    """Appends rows to ``episodes.jsonl``: one ``write`` of the whole line, then ``fsync``."""

    def __init__(self, path: Path) -> None:
        self.fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)

    def write(self, line: str) -> None:
        data = (line + "\n").encode()
        view = memoryview(data)
        while view:
            view = view[os.write(self.fd, view) :]
        os.fsync(self.fd)

    def close(self) -> None:
        os.close(self.fd)


def run_campaign(
    conditions: Sequence[int],
    methods: Sequence[str | MethodConfig],
    objects: Sequence[str] | str,
    trials: int,
    seed: int,
    out_dir: str | Path,
    workers: int | None = None,
    executor: str = "process",
    settings: EpisodeSettings | None = None,
    progress: bool = True,
    ray_address: str | None = None,
    belt: BeltPose | None = None,
) -> CampaignSummary:
    """Run (or resume, or extend) a campaign into ``out_dir`` (see the module docstring).

    Args:
        conditions: working conditions (1..7).
        methods: method names of :data:`seqspa.framework.METHODS` (or MethodConfigs, by their name).
        objects: object names (shipped or registered: :mod:`seqspa.object_registry`), paths of object
            folders or files (registered here), or ``"all"`` (the shipped five).
        trials: episodes per (condition, object) and method.
        seed: the campaign seed (episode seeds derive from it).
        out_dir: the campaign folder (created if needed).
        workers: parallel episodes (default ``os.cpu_count()``); ignored by ``"serial"``.
        executor: ``"process"``, ``"serial"`` or ``"ray"``.
        settings: episode settings (default :class:`EpisodeSettings`(), planning time measured).
        progress: show a tqdm progress bar on stderr.
        ray_address: a Ray cluster address (``executor="ray"``; None: a local instance).
        belt: the linear conditions' belt at a user's pose (recorded in ``campaign.json`` as
            ``belt``; the circular and wander conditions are refused with it); None: the default belt.

    Returns:
        What this call did (:class:`CampaignSummary`).

    Raises:
        CampaignError: bad parameters, a folder made with other parameters, a corrupt results file,
            another runner on the folder, or worker processes that keep dying.
    """
    wall0 = time.perf_counter()
    if executor not in EXECUTORS:
        raise CampaignError(f"executor must be one of {EXECUTORS}, got {executor!r}")
    if workers is not None and (int(workers) != workers or workers < 1):
        raise CampaignError(f"workers must be a positive integer or None, got {workers!r}")
    workers = int(workers or os.cpu_count() or 1)
    settings = settings or EpisodeSettings()
    if isinstance(objects, str):
        objects = [objects] if objects == "all" else objects.split(",")
    if isinstance(methods, str):
        methods = methods.split(",")
    requested = _parameters(conditions, methods, objects, trials, seed, settings)
    if belt is not None and belt != BeltPose():
        no_belt = [c for c in requested["conditions"] if c in (7, 10)]
        if no_belt:
            raise CampaignError(f"belt: conditions {no_belt} have no linear belt")
        for radius in LINEAR_RADIUS_M:  # the layout's belt radii bound where a turned belt goes
            try:
                belt.resolved(radius).check(BELT_LENGTH_M, BELT_WIDTH_M)
            except ValueError as error:
                raise CampaignError(f"belt: {error}") from None
        requested["belt"] = jsonable(belt)
    method_specs = dict(zip(requested["methods"], methods, strict=True))
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    with _locked(out):
        stored = read_campaign(out)
        parameters = requested if stored is None else _merge(stored, requested, out / CAMPAIGN_FILE)
        episodes_path = out / EPISODES_FILE
        rows = read_episodes(episodes_path, repair=True) if episodes_path.exists() else []
        _write_json_atomic(out / CAMPAIGN_FILE, parameters)
        done = {row_key(row) for row in rows}
        keys = campaign_keys(
            parameters["conditions"], parameters["methods"], parameters["objects"], parameters["trials"]
        )
        todo = [key for key in keys if key not in done]
        tasks = [
            {
                **key._asdict(),
                "episode_seed": episode_seed(parameters["seed"], key.condition, key.object_name, key.trial),
                "method_spec": method_specs.get(key.method, key.method),
                "settings": settings,
                "object": requested["object_entries"].get(key.object_name),
                "belt": belt,
            }
            for key in todo
        ]
        _LOG.info(
            "campaign %s: %d episodes, %d done, %d to run", out, len(keys), len(keys) - len(todo), len(todo)
        )
        n_run = n_errors = n_success = 0
        if tasks:
            if executor == "serial":
                results = serial(tasks)
            elif executor == "process":
                results = processes(tasks, workers)
            else:
                results = ray_tasks(tasks, workers, ray_address)
            from tqdm import tqdm

            writer = _RowWriter(episodes_path)
            bar = tqdm(
                total=len(keys),
                initial=len(keys) - len(todo),
                disable=not progress,
                file=sys.stderr,
                unit="episode",
                desc="campaign",
                dynamic_ncols=True,
            )
            try:
                for _task, line in results:
                    writer.write(line)
                    row = json.loads(line)
                    n_run += 1
                    n_success += bool(row["success"])
                    n_errors += row["failure"] == ERROR_FAILURE
                    bar.update(1)
                    bar.set_postfix(success=n_success, errors=n_errors, refresh=False)
            finally:
                bar.close()
                writer.close()
                with contextlib.suppress(Exception):
                    results.close()
    return CampaignSummary(
        out_dir=out,
        n_episodes=len(keys),
        n_skipped=len(keys) - len(todo),
        n_run=n_run,
        n_errors=n_errors,
        n_success=n_success,
        wall_time_s=time.perf_counter() - wall0,
    )
