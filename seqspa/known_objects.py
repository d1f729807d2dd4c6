"""Masses of known objects, and a density default for the others, for objects loaded without a mass.

:data:`KNOWN_MASSES_KG` holds the masses of the 21 YCB-Video objects as listed in the object table of
the YCB Object and Model Set paper (Calli, Singh, Walsman, Srinivasa, Abbeel, Dollar, "The YCB
object and model set: towards common benchmarks for manipulation research", ICAR 2015), keyed by
their YCB ids. A name matches an entry when it is the id (``025_mug``) or the id without its number
(``mug``): nothing looser, so ``travel_mug`` does not get the YCB mug's mass.

Any other object gets :data:`DEFAULT_DENSITY_KG_M3` times its volume (the mesh's own when it is
closed, else its convex hull's). Why 500 kg/m^3: packaged household goods span a factor of six. Over
the real YCB scans (``../shared/ycb``, closed after merging seams) the YCB masses give 189 kg/m^3
for the cracker box (dry food, air) and 986, 1046, 1094 and 1165 for the mustard bottle, the potted
meat can, the soup can and the bleach bottle (full, about water). 500 is close to the geometric mean
of the extremes (469), so its worst error is the smallest any single value allows: 0.43x the bleach
bottle's mass, 2.6x the cracker box's. A guessed mass is recorded as such (``mass_source``): the
lift test depends on it only weakly (the pads' 100 N grip holds kilograms), an episode's dynamics
more, so pass the real mass when it matters. A concave object's closed mesh counts its walls only;
an open scan's convex hull counts its cavity too (a mug's hull is mostly air).
"""

from __future__ import annotations

import re

DEFAULT_DENSITY_KG_M3 = 500.0
"""Density of an object without a given or known mass, kg/m^3 (packaged household goods)."""

KNOWN_MASSES_KG = {
    "002_master_chef_can": 0.414,
    "003_cracker_box": 0.411,
    "004_sugar_box": 0.514,
    "005_tomato_soup_can": 0.349,
    "006_mustard_bottle": 0.603,
    "007_tuna_fish_can": 0.171,
    "008_pudding_box": 0.187,
    "009_gelatin_box": 0.097,
    "010_potted_meat_can": 0.370,
    "011_banana": 0.066,
    "019_pitcher_base": 0.178,
    "021_bleach_cleanser": 1.131,
    "024_bowl": 0.147,
    "025_mug": 0.118,
    "035_power_drill": 0.895,
    "036_wood_block": 0.729,
    "037_scissors": 0.082,
    "040_large_marker": 0.0158,
    "051_large_clamp": 0.125,
    "052_extra_large_clamp": 0.202,
    "061_foam_brick": 0.028,
}
"""YCB id -> mass, kg (Calli et al. 2015, the 21 YCB-Video objects)."""

MASS_SOURCES = ("given", "known_objects", "density")
"""Where an object's mass came from: the caller, :data:`KNOWN_MASSES_KG`, or the density default."""

_ID = re.compile(r"^(\d{3})_(.+)$")
_SHORT = {_ID.sub(r"\2", key): key for key in KNOWN_MASSES_KG}


def known_object_id(name: str) -> str | None:
    """The YCB id of ``name`` (``"025_mug"`` or ``"mug"`` -> ``"025_mug"``), or None if not known."""
    text = name.strip().lower()
    if text in KNOWN_MASSES_KG:
        return text
    return _SHORT.get(text)


def default_mass(name: str, volume_m3: float) -> tuple[float, str]:
    """(mass kg, source) of an object without a given mass: a known object's, else the density default's.

    Args:
        name: object name (see :func:`known_object_id`).
        volume_m3: its solid volume, m^3 (> 0).
    """
    known = known_object_id(name)
    if known is not None:
        return KNOWN_MASSES_KG[known], "known_objects"
    return DEFAULT_DENSITY_KG_M3 * float(volume_m3), "density"
