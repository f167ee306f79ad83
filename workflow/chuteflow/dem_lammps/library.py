"""Loading the LAMMPS Python module of the PyPI wheel (`lammps[mpi]`, pinned in environment.txt)."""
from __future__ import annotations

import ctypes
import sys
from pathlib import Path


class LammpsUnavailable(ImportError):
    """The LAMMPS wheel is not installed or its shared library cannot be loaded."""


def _preload_mpi() -> None:
    """liblammps.so of the wheel links libmpi.so.12, which the `mpich` wheel puts into
    <venv>/lib; the `lmp` launcher sets LD_LIBRARY_PATH to it, `import lammps` does not.
    Loading libmpi by its full path first (RTLD_GLOBAL) satisfies the dependency, so
    neither users nor CI need LD_LIBRARY_PATH."""
    for lib in (Path(sys.prefix) / "lib", Path(sys.base_prefix) / "lib"):
        cand = lib / "libmpi.so.12"
        if cand.exists():
            ctypes.CDLL(str(cand), mode=ctypes.RTLD_GLOBAL)
            return


def load():
    """The `lammps` module; LammpsUnavailable with the reason if it cannot be loaded."""
    try:
        _preload_mpi()
        import lammps
    except (ImportError, OSError) as exc:
        raise LammpsUnavailable(
            f"simulate.engine: lammps needs the LAMMPS wheel (pip install 'lammps[mpi]', "
            f"pinned in environment.txt): {type(exc).__name__}: {exc}") from exc
    return lammps


def instance(lammps_module):
    """A quiet serial LAMMPS instance (no screen output, no log file)."""
    lmp = lammps_module.lammps(cmdargs=["-screen", "none", "-log", "none", "-nocite"])
    if not lmp.has_package("GRANULAR"):
        lmp.close()
        raise LammpsUnavailable("this LAMMPS build lacks the GRANULAR package")
    return lmp
