"""Mesh length units, and the size sanity check that catches a file loaded in the wrong unit.

A graspable object is between :data:`MIN_SIZE_M` (1 cm) and :data:`MAX_SIZE_M` (1 m) across (its
largest axis-aligned extent): the gripper opens 85 mm, so nothing near either bound is grasped
anyway. A mesh outside that range is refused, not warned about: a wrong unit never builds a usable
database, and a guessed mass (volume x density) would come out off by a factor of up to 10^9. The
error names the units that would make the object plausible (a 187 m STL: "is the file in
millimetres? pass units='mm'"); ``check_size=False`` (CLI ``--any-size``) loads it anyway.
"""

from __future__ import annotations

UNITS = {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "in": 0.0254}
"""Length unit name -> metres."""
UNIT_NAMES = {"m": "metres", "cm": "centimetres", "mm": "millimetres", "in": "inches"}
MIN_SIZE_M = 0.01
"""The smallest plausible graspable object (largest extent), m."""
MAX_SIZE_M = 1.0
"""The largest plausible graspable object (largest extent), m."""


def plausible_units(raw_size: float, units: str) -> list[str]:
    """The units (of :data:`UNITS`, not ``units``) in which a file ``raw_size`` units across is plausible."""
    return [
        name
        for name, scale in UNITS.items()
        if name != units and MIN_SIZE_M <= raw_size * scale <= MAX_SIZE_M
    ]


def check_object_size(name: str, size_m: float, units: str = "m") -> None:
    """Refuse an object whose largest extent ``size_m`` (m) is outside [1 cm, 1 m].

    Args:
        name: object name (for the message).
        size_m: its largest axis-aligned extent, m, after converting from ``units``.
        units: the unit the mesh was read in (a key of :data:`UNITS`).

    Raises:
        ValueError: the size is implausible; the message names the units that would fix it.
    """
    if MIN_SIZE_M <= size_m <= MAX_SIZE_M:
        return
    raw = size_m / UNITS[units]
    size = f"{size_m:.3g} m" if size_m >= MIN_SIZE_M else f"{size_m * 1000:.3g} mm"
    guesses = plausible_units(raw, units)
    if len(guesses) == 1:
        (unit,) = guesses
        advice = (
            f"is the file in {UNIT_NAMES[unit]}? pass units={unit!r} (--units {unit}), "
            f"which makes it {raw * UNITS[unit]:.3g} m across"
        )
    elif guesses:
        options = ", ".join(f"{UNIT_NAMES[u]} {raw * UNITS[u]:.3g} m (units={u!r})" for u in guesses)
        advice = f"is the file in another unit? {options}"
    else:
        advice = "no length unit makes it a graspable size: check the file"
    bound = "over 1 m" if size_m > MAX_SIZE_M else "under 1 cm"
    raise ValueError(
        f"object {name!r} is {size} across ({bound}, read in {UNIT_NAMES[units]}): {advice}; or pass "
        "check_size=False (--any-size) to load it anyway"
    )
