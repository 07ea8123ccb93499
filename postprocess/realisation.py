"""Edits a batch of runs makes to a run's materials file, shared by `postprocess.sweep` and
`postprocess.fracture_study`: per-run material edits and the realisation's flaw seed.

A realisation n > 0 of a run sets `particles.realisation = n` in the run config (the lattice
offset and rotation and the relaxation's start, src/config/particles.rs) and `flaw_seed = n`
in the rock's table of a copy of the materials file (the Weibull flaws, docs/materials.md),
so the run is one reproducible perturbation of the same scene."""

import tomllib
from pathlib import Path

from .toml_writer import dumps, set_path

MATERIAL_EDIT = "materials."
REMOVE = "(none)"


def edited_materials(materials_text, edits, rock=None, seed=None):
    """The materials document with `edits` ({"NAME.KEY": value}) applied and, when `seed` is
    given, `flaw_seed = seed` set in the rock's table."""
    doc = tomllib.loads(materials_text)
    for path, value in edits.items():
        name, _, key = path.partition(".")
        if name not in doc or not key or "." in key:
            raise ValueError(f"{MATERIAL_EDIT}{path}: the materials file has no table [{name}] "
                             f"with a key to set (use materials.NAME.KEY)")
        if value == REMOVE:
            doc[name].pop(key, None)
        else:
            doc[name][key] = value
    if seed is not None:
        if rock not in doc:
            raise ValueError(f"materials: no table [{rock}] for fill.rock")
        doc[rock]["flaw_seed"] = seed
    return dumps(doc)


def check_count(realisations, where):
    """The `realisations` setting of a batch file: an integer >= 0 (0: the run as configured)."""
    if not (isinstance(realisations, int) and not isinstance(realisations, bool)
            and realisations >= 0):
        raise ValueError(f"{where}: realisations = {realisations!r} must be an integer >= 0")
    return realisations


def apply(doc, n, base_dir, material_edits=None, where="batch"):
    """Make `doc` realisation n (None: as configured) with `material_edits`; returns the text
    of the run's own materials file, or None when the base file serves unchanged. The
    materials path in `doc` is made absolute (the run config is written elsewhere)."""
    material_edits = material_edits or {}
    scene = doc.setdefault("scene", {})
    materials = None
    if "materials" in scene:
        mpath = (Path(base_dir) / scene["materials"]).resolve()
        scene["materials"] = str(mpath)
        if n is not None or material_edits:
            materials = edited_materials(mpath.read_text(), material_edits,
                                         doc["fill"]["rock"], n)
    elif material_edits:
        raise ValueError(f"{where}: edits materials but the base config names no materials file")
    if n is not None:
        set_path(doc, "particles.realisation", n)
    return materials
