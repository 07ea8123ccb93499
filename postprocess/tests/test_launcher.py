"""postprocess/launcher.py with fake launchers on PATH: no Open MPI-only flag (MPICH's Hydra
refuses `--oversubscribe`), BLASTSPH_MPIEXEC first, none when there is no launcher."""

import subprocess

import pytest

from postprocess import launcher

# Hydra's answer to an option it does not know, as mpiexec.mpich gives it.
HYDRA = """#!/bin/sh
for a in "$@"; do
  case "$a" in --oversubscribe) echo "match_arg: unrecognized argument oversubscribe" >&2; exit 255 ;; esac
done
echo "started $*"
"""


def fake(folder, name, text):
    folder.mkdir(exist_ok=True)
    path = folder / name
    path.write_text(text)
    path.chmod(0o755)
    return path


@pytest.fixture(autouse=True)
def no_override(monkeypatch):
    monkeypatch.delenv("BLASTSPH_MPIEXEC", raising=False)


def test_mpirun_on_path_without_openmpi_flags(tmp_path, monkeypatch):
    fake(tmp_path / "bin", "mpirun", HYDRA)
    monkeypatch.setenv("PATH", str(tmp_path / "bin"))
    cmd = launcher.mpirun(3)
    assert cmd == ["mpirun", "-n", "3"]
    done = subprocess.run(cmd + ["true"], capture_output=True, text=True, env=launcher.env())
    assert done.returncode == 0 and done.stdout == "started -n 3 true\n", done.stderr
    env = launcher.env()
    assert env["OMPI_ALLOW_RUN_AS_ROOT"] == env["OMPI_ALLOW_RUN_AS_ROOT_CONFIRM"] == "1"
    assert env["OMPI_MCA_rmaps_base_oversubscribe"] == "1"


def test_blastsph_mpiexec_first(tmp_path, monkeypatch):
    fake(tmp_path / "bin", "mpirun", HYDRA)
    monkeypatch.setenv("PATH", str(tmp_path / "bin"))
    monkeypatch.setenv("BLASTSPH_MPIEXEC", "mpiexec.mpich")
    assert launcher.mpirun(2) == ["mpiexec.mpich", "-n", "2"]
    monkeypatch.setenv("BLASTSPH_MPIEXEC", "srun --mpi=pmix")
    assert launcher.mpirun(4) == ["srun", "--mpi=pmix", "-n", "4"]


def test_no_launcher(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    assert launcher.command() is None
    with pytest.raises(RuntimeError, match="BLASTSPH_MPIEXEC"):
        launcher.mpirun(2)
