"""The combined UR5 + parallel-gripper URDF that Pinocchio, coal and pybullet all load.

The UR5 description comes from the ``example-robot-data`` wheel; the gripper is the project's own
(``assets/grippers/parallel_2f85.urdf``). :func:`robot_urdf_path` composes the two into one URDF file
(gripper mounted on ``tool0``, ``package://`` mesh paths resolved to absolute paths, ROS-only tags
dropped) and caches it, keyed by its content.

This module uses only the standard library, so CMake can run it as a script before the package is
built: ``python seqspa/robot_description.py --assets assets --out build/ur5_2f85.urdf``.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import sys
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

ARM_URDF_RELPATH = "example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"
GRIPPER_URDF_RELPATH = "grippers/parallel_2f85.urdf"
MOUNT_LINK = "tool0"
ROBOT_NAME = "ur5_2f85"
# ee_link carries a 1 cm placeholder box in the UR5 URDF; the gripper replaces it.
PLACEHOLDER_COLLISION_LINKS = ("ee_link",)


def cmeel_share_dir() -> Path:
    """The ``cmeel.prefix/share`` folder of the installed Pinocchio / example-robot-data wheels."""
    for entry in sys.path:
        candidate = Path(entry or ".") / "cmeel.prefix" / "share"
        if (candidate / ARM_URDF_RELPATH).is_file():
            return candidate
    raise FileNotFoundError(
        "seqspa: the UR5 description was not found: install the PyPI package 'example-robot-data' "
        f"(looked for cmeel.prefix/share/{ARM_URDF_RELPATH} on sys.path)"
    )


def assets_dir() -> Path:
    """The project's ``assets/`` folder: inside the installed package, else the source tree's."""
    here = Path(__file__).resolve().parent
    for candidate in (here / "assets", here.parent / "assets"):
        if (candidate / GRIPPER_URDF_RELPATH).is_file():
            return candidate
    raise FileNotFoundError(f"seqspa: assets folder with {GRIPPER_URDF_RELPATH} not found near {here}")


def _resolve_package_uri(uri: str, package_dirs: list[Path]) -> str:
    if not uri.startswith("package://"):
        return uri
    relative = uri[len("package://") :]
    for root in package_dirs:
        path = root / relative
        if path.is_file():
            return str(path)
    raise FileNotFoundError(f"seqspa: mesh {uri!r} not found under any of {[str(p) for p in package_dirs]}")


def compose_robot_urdf(arm_urdf: Path, gripper_urdf: Path, package_dirs: list[Path]) -> str:
    """Return the URDF text of the arm with the gripper fixed to :data:`MOUNT_LINK`.

    Args:
        arm_urdf: the UR5 URDF file.
        gripper_urdf: the gripper URDF file; its root link is mounted on ``tool0`` with identity pose.
        package_dirs: folders against which ``package://`` URIs are resolved.
    """
    arm = ET.parse(arm_urdf).getroot()
    gripper = ET.parse(gripper_urdf).getroot()
    for tag in ("gazebo", "transmission"):
        for element in arm.findall(tag):
            arm.remove(element)
    for link in arm.findall("link"):
        if link.get("name") in PLACEHOLDER_COLLISION_LINKS:
            for collision in link.findall("collision"):
                link.remove(collision)
    arm_links = {link.get("name") for link in arm.findall("link")}
    if MOUNT_LINK not in arm_links:
        raise ValueError(f"seqspa: arm URDF {arm_urdf} has no link {MOUNT_LINK!r} to mount the gripper on")

    children = [joint.find("child") for joint in gripper.findall("joint")]
    if any(child is None for child in children):
        raise ValueError(f"seqspa: gripper URDF {gripper_urdf} has a joint without a <child>")
    child_links = {child.get("link") for child in children if child is not None}
    names = [str(link.get("name")) for link in gripper.findall("link")]
    roots = [name for name in names if name not in child_links]
    if len(roots) != 1:
        raise ValueError(
            f"seqspa: gripper URDF {gripper_urdf} must have exactly one root link, found {roots}"
        )

    for element in list(gripper):
        if element.tag in ("link", "joint", "material"):
            arm.append(element)
    mount = ET.SubElement(arm, "joint", name="gripper_mount_joint", type="fixed")
    ET.SubElement(mount, "parent", link=MOUNT_LINK)
    ET.SubElement(mount, "child", link=roots[0])
    ET.SubElement(mount, "origin", xyz="0 0 0", rpy="0 0 0")

    for mesh in arm.iter("mesh"):
        mesh.set("filename", _resolve_package_uri(mesh.get("filename", ""), package_dirs))
    arm.set("name", ROBOT_NAME)
    ET.indent(arm)
    return '<?xml version="1.0"?>\n' + ET.tostring(arm, encoding="unicode") + "\n"


def seqspa_cache_dir(kind: str) -> Path:
    """seqspa's cache folder for one kind of generated file: ``$XDG_CACHE_HOME/seqspa/<kind>``
    (default ``~/.cache``); not created here."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "seqspa" / kind


def robot_urdf_path(cache_dir: Path | None = None, assets: Path | None = None) -> Path:
    """Compose the UR5 + gripper URDF (if not cached yet) and return its path.

    Args:
        cache_dir: where to write it; default ``$XDG_CACHE_HOME/seqspa/robots`` (a temp folder when
            that is not writable).
        assets: the project's assets folder; default :func:`assets_dir`.
    """
    share = cmeel_share_dir()
    text = compose_robot_urdf(
        share / ARM_URDF_RELPATH, (assets or assets_dir()) / GRIPPER_URDF_RELPATH, [share]
    )
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    for folder in (cache_dir or seqspa_cache_dir("robots"), Path(tempfile.gettempdir()) / "seqspa-robots"):
        path = Path(folder) / f"{ROBOT_NAME}-{digest}.urdf"
        try:
            if not path.is_file() or path.read_text() != text:
                path.parent.mkdir(parents=True, exist_ok=True)
                tmp = path.with_suffix(f".{os.getpid()}.tmp")
                tmp.write_text(text)
                tmp.replace(path)
            return path
        except OSError:
            continue
    raise OSError("seqspa: could not write the composed robot URDF to any cache folder")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Write the combined UR5 + gripper URDF.")
    parser.add_argument("--assets", type=Path, default=None, help="the project's assets folder")
    parser.add_argument("--out", type=Path, required=True, help="output URDF file")
    args = parser.parse_args(argv)
    share = cmeel_share_dir()
    text = compose_robot_urdf(
        share / ARM_URDF_RELPATH, (args.assets or assets_dir()) / GRIPPER_URDF_RELPATH, [share]
    )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
