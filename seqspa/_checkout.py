"""A source checkout has no built extension: take ``_core`` from the installed seqspa.

``python -m seqspa...`` from the checkout's root puts the checkout first on ``sys.path``, so its
``seqspa/`` (sources only) shadows the installed package. This module, imported first by
``seqspa/__init__.py``, then appends the installed package's folder of this interpreter (``make
setup`` installs it from the same sources) to the package's search path, so that ``seqspa._core``
(and its rpath to the Pinocchio and coal libraries) is found there.
"""

from __future__ import annotations

import sysconfig
from pathlib import Path

import seqspa


def _use_installed_core() -> None:
    here = Path(seqspa.__file__).resolve().parent
    if any(here.glob("_core*.so")) or any(here.glob("_core*.pyd")):
        return  # an installed package, or a checkout with an in-place build
    for key in ("platlib", "purelib"):
        installed = Path(sysconfig.get_paths()[key]) / "seqspa"
        if installed.resolve() != here and any(installed.glob("_core*")):
            seqspa.__path__.append(str(installed))
            return


_use_installed_core()
