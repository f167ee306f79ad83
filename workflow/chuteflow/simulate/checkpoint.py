"""Checkpoints: the state a run changes, saved atomically at window ends and resumed from."""
from __future__ import annotations

import hashlib
import json
import pickle
import sys
from dataclasses import dataclass
from pathlib import Path

import xarray as xr

from ..core.config import code_version
from ..core.io import atomic_path
from ..core.scene import Scene
from ..engines import pymunk as dem
from . import column
from .lid import LidServo
from .sampling import Recorder, WindowAccumulator
from .steady import PrecisionTarget, SteadyMonitor


class Checkpoint:
    """The full state of a run at its last window end (grains, velocities, spins, plate,
    lid and servo, records, diagnostics and the steady-state monitor; see
    dem.Chute.__getstate__), pickled atomically to a hidden file beside the run's output.  A rerun of a
    killed job resumes from it and loses at most one window of work.  A checkpoint written
    with other settings (fingerprint) or unreadable is discarded, never used.  The resumed
    run continues from the same state, but without Chipmunk's cached contact impulses (its
    warm start): the continuation is statistically equivalent, not bit-identical
    (tests/test_resume.py)."""

    def __init__(self, path: str | Path, fingerprint: str):
        self.path, self.fingerprint = Path(path), fingerprint

    @classmethod
    def for_output(cls, out_path: str | Path, *identity) -> "Checkpoint":
        out = Path(out_path)
        blob = json.dumps(identity, sort_keys=True, default=str).encode()
        return cls(out.with_name(f".{out.name}.checkpoint"), hashlib.sha256(blob).hexdigest())

    def save(self, state: "RunState") -> None:
        with atomic_path(self.path) as tmp, open(tmp, "wb") as fh:
            pickle.dump({"fingerprint": self.fingerprint, "state": state}, fh,
                        protocol=pickle.HIGHEST_PROTOCOL)

    def read(self) -> bytes | None:
        """The saved bytes (None: no checkpoint; b"": unreadable, discarded by load)."""
        if not self.path.exists():
            return None
        try:
            return self.path.read_bytes()
        except OSError:
            return b""

    def load(self, log=sys.stderr) -> "RunState | None":
        blob = self.read()
        if blob is None:
            return None
        try:
            saved = pickle.loads(blob)
        except Exception as exc:  # noqa: BLE001 - a damaged checkpoint is discarded, never trusted
            print(f"[simulate] checkpoint {self.path} unreadable ({type(exc).__name__}); "
                  "starting afresh", file=log, flush=True)
            self.remove()
            return None
        if saved.get("fingerprint") != self.fingerprint:
            print(f"[simulate] checkpoint {self.path} was written with other settings; "
                  "starting afresh", file=log, flush=True)
            self.remove()
            return None
        return saved["state"]

    def remove(self) -> None:
        self.path.unlink(missing_ok=True)



@dataclass
class RunState:
    """Everything a run changes as it goes: what a checkpoint saves."""
    chute: dem.Chute
    servo: LidServo | None
    monitor: SteadyMonitor
    recorder: Recorder
    acc: WindowAccumulator
    precision: PrecisionTarget
    column: column.ColumnAccumulator
    diag: dict
    win: dict
    st_prev: dict
    top_prev: float
    t_step: float = 0.0   # seconds spent in space.step
    k: int = 0            # samples done
    wall: float = 0.0     # wall seconds of earlier (killed) attempts



def checkpoint_for(out_path, scene: Scene, cfg: dict, packing: xr.Dataset) -> Checkpoint:
    """The run's checkpoint, fingerprinted by scene, settings, packing and the simulate
    stage's code version: a run killed, then resumed after a code edit, must not continue
    state made by other code."""
    return Checkpoint.for_output(out_path, scene.id, cfg["physics"], cfg["simulate"],
                                 packing.attrs.get("title"), int(packing.sizes["grain"]),
                                 code_version("simulate", cfg["simulate"].get("engine", "pymunk")))
