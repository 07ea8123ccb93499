"""The MPI launcher that the drivers (loading, sweep, fracture_study) and the tests start blastsph
with: the command in ``BLASTSPH_MPIEXEC`` if set (e.g. ``srun`` or ``mpiexec.mpich``), else
``mpirun``. Open MPI is allowed to run as root and to start more ranks than cores by environment
variables (:func:`env`), not by its ``--oversubscribe`` flag, which MPICH's Hydra refuses; Hydra
needs neither, and the variables are harmless there.
"""

from __future__ import annotations

import os
import shlex
import shutil


def command():
    """The launcher command as a list, or None when there is none (no BLASTSPH_MPIEXEC, no mpirun)."""
    cmd = os.environ.get("BLASTSPH_MPIEXEC", "").strip()
    if cmd:
        return shlex.split(cmd)
    return ["mpirun"] if shutil.which("mpirun") else None


def mpirun(ranks):
    """`LAUNCHER -n RANKS` as a list; raises RuntimeError when there is no launcher."""
    cmd = command()
    if not cmd:
        raise RuntimeError("no MPI launcher: mpirun not found (set BLASTSPH_MPIEXEC)")
    return cmd + ["-n", str(ranks)]


def env():
    """os.environ with Open MPI allowed to run as root and to start more ranks than cores."""
    return dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
                OMPI_MCA_rmaps_base_oversubscribe="1")
