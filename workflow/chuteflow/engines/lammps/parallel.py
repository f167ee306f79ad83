"""One LAMMPS instance over several MPI ranks (simulate.lammps.ranks > 1): the communicator,
and whole arrays from the ranks' own rows.

Every rank runs the same Python driver and issues the same LAMMPS commands (all of them
collective).  LAMMPS keeps on each rank only the atoms it owns, and each contact row of
`compute pair/local` on one rank only; `rows` gathers them so that every rank holds the same
whole array, in the same order (rank by rank, then sorted by atom id or canonically by the
caller), and so takes the same decisions (lid servo, steady state, guards) bit for bit.
mpi4py is imported only here, and only for a run on several ranks."""
from __future__ import annotations

import pickle

import numpy as np


def world(ranks: int):
    """MPI_COMM_WORLD of mpi4py, checked to hold `ranks` processes."""
    try:
        from mpi4py import MPI
    except ImportError as exc:
        from .library import LammpsUnavailable

        raise LammpsUnavailable(
            f"simulate.lammps.ranks = {ranks} needs mpi4py (pinned in environment.txt, "
            f"built against the MPICH of the lammps[mpi] wheel): {exc}") from exc
    comm = MPI.COMM_WORLD
    if comm.size != ranks:
        raise ValueError(
            f"simulate.lammps.ranks = {ranks}, but this process is one of {comm.size} MPI "
            f"rank(s): start it as `mpiexec -n {ranks} python -m chuteflow.simulate run ...` "
            "(the Snakemake rule does)")
    return comm


def rows(comm, local: np.ndarray) -> np.ndarray:
    """The rows of every rank's `local` array, rank 0's first: the same array on every rank."""
    parts = comm.allgather(np.ascontiguousarray(local))
    return np.concatenate(parts, axis=0)


def same_on_all_ranks(comm, value) -> bool:
    """Whether every rank holds the same `value` (a small picklable tuple), compared as its
    pickle, so that NaN equals NaN and 0.1 + 0.2 differs from 0.3."""
    blobs = comm.allgather(pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL))
    return all(b == blobs[0] for b in blobs[1:])
