"""``--object-dir`` and object names or paths on the command line (:mod:`seqspa.object_registry`)."""

from __future__ import annotations

import argparse

__all__ = ["add_object_dir", "one_object", "register_dirs"]


def register_dirs(folders: list[str] | None) -> None:
    """Register the objects of every ``--object-dir`` folder (``object_registry.register_folder``)."""
    from seqspa.object_registry import register_folder

    for folder in folders or []:
        register_folder(folder)


def one_object(text: str, folders: list[str] | None) -> str:
    """The one object a name or path names (after ``--object-dir``), checked for an episode."""
    from seqspa.object_registry import resolve_objects, validate_object

    register_dirs(folders)
    names = resolve_objects([text])
    if len(names) != 1:
        raise ValueError(
            f"{text} holds {len(names)} objects ({', '.join(names)}): pass one name with --object-dir"
        )
    validate_object(names[0])
    return names[0]


def add_object_dir(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--object-dir",
        action="append",
        metavar="DIR",
        help="a folder of user objects (<name>.grasps.npz + mesh; repeatable; also $SEQSPA_OBJECT_PATH)",
    )
