"""The checked-in type stubs of the C++ extension (``seqspa/_core.pyi``) are what pybind11-stubgen
makes of the built ``seqspa._core``: a binding changed without regenerating them fails here.

Regenerate with ``make stubs`` (``python tests/test_core_stubs.py --write``).
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
STUBS = ROOT / "seqspa" / "_core.pyi"
# default arguments that are bound C++ objects print as "<... object at 0x...>": stubgen writes "..."
STUBGEN_OPTIONS = (
    "--numpy-array-wrap-with-annotated",
    "--ignore-invalid-expressions",
    r"<.* object at 0x[0-9a-f]+>",
)


def generated_stubs(out_dir: Path) -> str:
    """The stubs pybind11-stubgen writes for the built extension, run from the checkout's root."""
    done = subprocess.run(
        [sys.executable, "-m", "pybind11_stubgen", "seqspa._core", "-o", str(out_dir), *STUBGEN_OPTIONS],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    if done.returncode != 0:
        raise RuntimeError(f"pybind11-stubgen failed:\n{done.stderr[-2000:]}")
    return (out_dir / "seqspa" / "_core.pyi").read_text()


def test_the_checked_in_stubs_match_the_built_extension(tmp_path: Path) -> None:
    pytest.importorskip("pybind11_stubgen", reason="pybind11-stubgen is a [dev] extra")
    assert generated_stubs(tmp_path) == STUBS.read_text(), "stale seqspa/_core.pyi: run `make stubs`"


def test_the_stubs_name_every_public_name_of_the_extension() -> None:
    import seqspa._core as core

    text = STUBS.read_text()
    public = [name for name in dir(core) if not name.startswith("_")]
    assert public and all(f"'{name}'" in text for name in public)


if __name__ == "__main__" and sys.argv[1:] == ["--write"]:
    with tempfile.TemporaryDirectory() as folder:
        STUBS.write_text(generated_stubs(Path(folder)))
