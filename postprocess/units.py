"""A tiny reader for the config's quantities ("48 mm", "0 deg", "0.7 ms") -> SI floats.

Only the units post-processing needs (lengths, times, angles, pressures, velocities); a bare
number is already SI, as in the Rust config reader.
"""

import math
import re

_SCALE = {
    "m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6, "km": 1e3,
    "s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9,
    "Pa": 1.0, "kPa": 1e3, "MPa": 1e6, "GPa": 1e9, "bar": 1e5,
    "deg": math.pi / 180.0, "rad": 1.0,
    "m/s": 1.0, "km/s": 1e3,
}

_NUMBER = re.compile(r"\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*(.*?)\s*$")


def si(value, field="value"):
    """SI value of a bare number or a "number unit" string; errors name the field."""
    if isinstance(value, bool):
        raise ValueError(f"{field} = {value!r}: expected a number or a quantity")
    if isinstance(value, (int, float)):
        return float(value)
    if not isinstance(value, str):
        raise ValueError(f"{field} = {value!r}: expected a number or a quantity")
    match = _NUMBER.fullmatch(value)
    if not match:
        raise ValueError(f"{field} = {value!r}: does not start with a number")
    number, unit = float(match.group(1)), match.group(2)
    if unit == "":
        return number
    if unit not in _SCALE:
        raise ValueError(f"{field} = {value!r}: unknown unit {unit!r}")
    return number * _SCALE[unit]


def length_mm(metres):
    """A length as the config writes it, in millimetres ("500 mm")."""
    return f"{metres * 1e3:.10g} mm"
