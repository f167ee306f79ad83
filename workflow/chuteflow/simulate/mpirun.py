"""One LAMMPS scene run spread over MPI ranks (simulate.lammps.ranks > 1): the simulate stage's
I/O edge (chuteflow.simulate.driver.run) for N processes, and its launcher.

    mpiexec -n N python -m chuteflow.simulate run SCENE PACKING.nc PARAMS.json OUT.nc

PARAMS.json holds what the Snakemake rule passes as `params.cfg` ({"physics": ...,
"simulate": ...}, the scene's section: chuteflow.core.scene.scene_params), with engine lammps and
lammps.ranks = N.  Every rank runs the same driver (SceneRun) on one LAMMPS instance spanning
all ranks; the chute's arrays are the whole ones on every rank (chuteflow.engines.lammps.parallel),
so every rank steps, samples and decides alike.  At each window end the ranks check that
they took the same decisions (steady-state verdict, lid load, sample count) and stop the run
if they ever did not.  Only rank 0 logs, saves the checkpoint and writes the run file, which
has the variables and attributes of a one-rank run (its numbers are another realisation:
the ranks add forces in another order).  An exception on any rank aborts all of them.

The driver's own modules are not edited for this (their code version is the pymunk runs'
too, and an edit would rerun every pymunk run): this module wraps them.
`launch` starts the N processes from one (the Snakemake job: workflow/scripts/simulate_mpi.py).
"""
from __future__ import annotations

import argparse
import json
import os
import pickle
import shlex
import subprocess
import sys
import time
import traceback
from pathlib import Path

from ..core.config import lammps_ranks
from ..core.io import atomic_path, open_dataset, provenance, write_dataset
from ..core.scene import Scene
from ..engines.contract import DEMError
from ..engines.lammps import parallel
from .checkpoint import Checkpoint, checkpoint_for
from .driver import SceneRun


class RankCheckpoint(Checkpoint):
    """The run's checkpoint on N ranks: every rank pickles (the chute's state is gathered
    from all of them), rank 0 writes; rank 0 reads and every rank unpickles the same bytes
    (each rebuilds its part of the LAMMPS instance)."""

    def __init__(self, path, fingerprint: str, comm):
        super().__init__(path, fingerprint)
        self.comm = comm

    def save(self, state) -> None:
        blob = pickle.dumps({"fingerprint": self.fingerprint, "state": state},
                            protocol=pickle.HIGHEST_PROTOCOL)
        if self.comm.rank == 0:
            with atomic_path(self.path) as tmp:
                Path(tmp).write_bytes(blob)

    def read(self) -> bytes | None:
        """Rank 0 reads, every rank gets the same bytes (Checkpoint.load validates them)."""
        return self.comm.bcast(super().read() if self.comm.rank == 0 else None, root=0)

    def remove(self) -> None:
        if self.comm.rank == 0:
            super().remove()


class RankRun(SceneRun):
    """SceneRun on one of N ranks: at every window end, the ranks' decisions compared."""

    def __init__(self, *args, comm, **kwargs):
        super().__init__(*args, **kwargs)
        self.comm = comm

    def end_window(self, travel, st, tag):
        verdict = super().end_window(travel, st, tag)
        rs = self.rs
        decision = (verdict, rs.k, None if rs.servo is None else rs.servo.force,
                    rs.win["flux"][-1], rs.win["plate_load"][-1])
        if not parallel.same_on_all_ranks(self.comm, decision):
            raise DEMError(f"{tag}: the {self.comm.size} MPI ranks took different decisions "
                           "at this window end (their gathered arrays differ); stopping")
        return verdict


def run(scene_id: str, packing_path: str, cfg: dict, out_path: str, comm,
        log=sys.stderr) -> None:
    """The simulate stage on this rank (every rank calls it): as driver.run, with rank 0
    alone writing."""
    t0 = time.perf_counter()
    root = comm.rank == 0
    scene = Scene.parse(scene_id)
    packing = open_dataset(packing_path, stage="pack", require=("radius", "x", "y"))
    ckpt = checkpoint_for(out_path, scene, cfg, packing)
    ckpt = RankCheckpoint(ckpt.path, ckpt.fingerprint, comm)
    runner = RankRun(scene, packing, cfg["physics"], cfg["simulate"], log, checkpoint=ckpt,
                     comm=comm)
    try:
        ds = runner.run()
    finally:
        rs = getattr(runner, "rs", None)
        if rs is not None:
            rs.chute.close()  # on every rank, before MPI finalises
    if root:
        ds.attrs.update(provenance("simulate", cfg, time.perf_counter() - t0,
                                   scene=scene.as_dict(), packing=str(packing_path)))
        write_dataset(ds, out_path)
    ckpt.remove()  # the run is complete: its checkpoint must not outlive it
    comm.Barrier()  # the run file is whole before any rank reports success


def main(argv=None) -> int:
    """`python -m chuteflow.simulate run ...` on each of N ranks."""
    ap = argparse.ArgumentParser(prog="python -m chuteflow.simulate run",
                                 description="one LAMMPS scene run on the MPI ranks this "
                                 "process is one of (start it with mpiexec -n N)")
    ap.add_argument("scene")
    ap.add_argument("packing")
    ap.add_argument("params", help="JSON: {physics: ..., simulate: ...} (the rule's params.cfg)")
    ap.add_argument("out")
    args = ap.parse_args(argv)
    cfg = json.loads(Path(args.params).read_text())
    comm = parallel.world(lammps_ranks(cfg["simulate"]))
    root = comm.rank == 0
    log = sys.stderr if root else open(os.devnull, "w")  # noqa: SIM115 - for the whole run
    try:
        run(args.scene, args.packing, cfg, args.out, comm, log)
    except BaseException as exc:  # noqa: BLE001 - any rank's failure ends every rank
        if root:
            traceback.print_exc()
        else:
            print(f"[simulate {args.scene}, MPI rank {comm.rank}] {type(exc).__name__}: {exc}",
                  file=sys.stderr)
            time.sleep(1.0)  # rank 0's report first, when it fails too
        sys.stderr.flush()
        if comm.size > 1:
            comm.Abort(1)  # never leave a rank waiting in a collective for one that quit
        return 1
    return 0


def launcher_command(launcher: str, ranks: int, scene_id: str, packing_path: str,
                     params_path: str, out_path: str) -> list[str]:
    """The command line that starts the run on `ranks` ranks with `launcher` (mpiexec, or
    e.g. `srun --mpi=pmi2`), with this Python."""
    return [*shlex.split(launcher), "-n", str(ranks), sys.executable, "-m",
            "chuteflow.simulate", "run", scene_id, str(packing_path), str(params_path),
            str(out_path)]


def launch(scene_id: str, packing_path: str, cfg: dict, out_path: str, log,
           launcher: str = "mpiexec", threads: int | None = None) -> None:
    """Run the scene on simulate.lammps.ranks MPI ranks from this one process and wait;
    their output goes to `log` (an open file).  RuntimeError if the run failed."""
    ranks = lammps_ranks(cfg["simulate"])
    if threads is not None and threads < ranks:
        print(f"[simulate {scene_id}] {ranks} MPI ranks on {threads} core(s) (snakemake "
              "--cores is below simulate.lammps.ranks): the ranks share cores", file=log,
              flush=True)
    out = Path(out_path)
    params = out.with_name(f".{out.name}.params.json")
    params.parent.mkdir(parents=True, exist_ok=True)
    params.write_text(json.dumps(cfg, sort_keys=True))
    # the ranks import the chuteflow this process runs
    env = dict(os.environ)
    here = str(Path(__file__).resolve().parents[2])
    env["PYTHONPATH"] = os.pathsep.join(p for p in (here, env.get("PYTHONPATH")) if p)
    cmd = launcher_command(launcher, ranks, scene_id, packing_path, params, out_path)
    print(f"[simulate {scene_id}] {shlex.join(cmd)}", file=log, flush=True)
    try:
        res = subprocess.run(cmd, stdin=subprocess.DEVNULL, stdout=log, stderr=log, env=env)
    finally:
        params.unlink(missing_ok=True)
    if res.returncode != 0:
        raise RuntimeError(f"the {ranks}-rank LAMMPS run of {scene_id} failed (exit code "
                           f"{res.returncode}): {shlex.join(cmd)}")
