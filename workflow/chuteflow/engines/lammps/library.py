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


def commands(lmp, cmds) -> None:
    """Send `cmds` to the instance `lmp`; LAMMPS' plain Exception becomes a DEMError."""
    from ..contract import DEMError

    try:
        for c in cmds:
            lmp.command(c)
    except Exception as exc:  # LAMMPS raises plain Exception
        raise DEMError(f"LAMMPS: {exc}") from exc


def instance(lammps_module, comm=None):
    """A quiet LAMMPS instance (no screen output, no log file): serial, or spanning the
    ranks of the mpi4py communicator `comm` (every rank calls this, and every later
    command, together)."""
    args = ["-screen", "none", "-log", "none", "-nocite"]
    if comm is None:
        lmp = lammps_module.lammps(cmdargs=args)
        # LAMMPS without a communicator takes MPI_COMM_WORLD: under `mpiexec -n N` with
        # ranks left at 1, every process would hold a slice of one shared instance while
        # this code treats its arrays as whole
        world = lmp.extract_setting("world_size")
        if world != 1:
            lmp.close()
            raise ValueError(f"LAMMPS runs on {world} MPI ranks but simulate.lammps.ranks is "
                             f"1: set simulate.lammps.ranks: {world}, or start one process")
    else:
        lmp = lammps_module.lammps(comm=comm, cmdargs=args)
    if not lmp.has_package("GRANULAR"):
        lmp.close()
        raise LammpsUnavailable("this LAMMPS build lacks the GRANULAR package")
    return lmp


def run_closed(spec_cls, run_cls, cell: dict, contact: dict, progress=None):
    """Build one study cell (`spec_cls(**cell)`, the contact law of `contact`), run it on
    its own LAMMPS instance (`run_cls`) and close that instance whatever happens; returns
    the spec, the numerics, the run's output and the wall seconds from the build on."""
    import time

    from .params import LammpsNumerics

    spec = spec_cls(**cell)
    numerics = LammpsNumerics.from_params(contact)
    t0 = time.perf_counter()
    run = run_cls(spec, numerics, progress=progress)
    try:
        out = run.run()
    finally:
        run.close()
    return spec, numerics, out, time.perf_counter() - t0

