"""A rule's cluster resources: runtime, MPI ranks and their starter.

Plumbing (config.PLUMBING): what a job asks a cluster for never changes what it computes, so
editing this reruns nothing.  It sits apart from config.py because it reads the packing's
geometry (pack.py), which itself reads config.pack_params."""
from __future__ import annotations

import math
import sys
from pathlib import Path

from ..core.config import lammps_ranks, pack_params
from ..core.geometry import column_height, grain_count, periodic_length
from ..core.scene import Scene, packing_id, parse_packing_id

# grain-steps per second of one core, a conservative floor of the measured 0.26-0.9 M
# (README, benchmarks): what a cluster job's runtime is sized from
RUNTIME_GRAIN_STEPS_PER_S = 2.0e5
# the same for one LAMMPS rank: measured 11-12 M on a free Xeon core (studies/lammps/
# mpi_speed.md) and 4.6-5 M a rank on this EPYC beside other jobs (2b = 44 free column)
RUNTIME_LAMMPS_GRAIN_STEPS_PER_S = 3.0e6


def _grains(config: dict, scene: Scene, packing: str) -> int:
    """The grains of `packing` (its column height x 2b at the packed fraction)."""
    pk = pack_params(packing, config)["pack"]
    ph = config["physics"]
    return grain_count(scene.width, column_height(scene, pk), pk["packed_fraction"],
                       ph["grain_diameters"], ph["fraction_small"])


def simulate_runtime_minutes(config: dict, scene: Scene, sim: dict) -> int:
    """A cluster runtime (minutes) for one DEM run: its grains (column height x 2b at the
    packed fraction) times the steps of a run that becomes steady late (min_travel plus
    measure_windows + 4 windows), at RUNTIME_GRAIN_STEPS_PER_S (LAMMPS: its own step and
    RUNTIME_LAMMPS_GRAIN_STEPS_PER_S a rank), twice over; at least 30.  `sim` is the scene's
    own section (scene.scene_params: its width's numerics or LAMMPS tier)."""
    if scene.column == "periodic":   # no packing: 2b x L at the cell's fill fraction
        q, ph = sim["periodic"], config["physics"]
        wall = ph.get("wall") or {}
        L = periodic_length(scene.width, q, float(wall.get("rod_spacing")
                                                  or wall.get("rod_diameter", 1.0)))
        n = grain_count(scene.width, L, q["fill_fraction"], ph["grain_diameters"],
                        ph["fraction_small"])
        travel = q["settle_travel"] + sim["measure_windows"] * sim["window_travel"]
    else:
        n = _grains(config, scene, packing_id(scene, config["scenes"]))
        travel = sim["min_travel"] + (sim["measure_windows"] + 4) * sim["window_travel"]
    if sim.get("engine", "pymunk") == "lammps":
        dt, rate = sim["lammps"]["dt"], RUNTIME_LAMMPS_GRAIN_STEPS_PER_S * lammps_ranks(sim)
    else:
        dt, rate = sim["numerics"]["dt"], RUNTIME_GRAIN_STEPS_PER_S
    steps = travel / (sim["plate_speed"] * dt)
    return max(30, int(math.ceil(2.0 * n * steps / rate / 60.0)))


def pack_runtime_minutes(config: dict, packing: str) -> int:
    """A cluster runtime (minutes) for one packing: its grains times the steps of a settle
    that takes its whole max_settle_time, at RUNTIME_GRAIN_STEPS_PER_S, twice over; at least
    15.  Settling is near that rate (2b = 44 full column: 17k grains settled at t = 372 in
    2,419 CPU-s, 2.6e5 grain-steps/s), and a tall column takes minutes to an hour."""
    scene, _ = parse_packing_id(packing)
    pk = pack_params(packing, config)["pack"]
    steps = pk["max_settle_time"] / pk["numerics"]["dt"]
    n = _grains(config, scene, packing)
    return max(15, int(math.ceil(2.0 * n * steps / RUNTIME_GRAIN_STEPS_PER_S / 60.0)))


def mpi_launcher() -> str:
    """The MPI starter of a run on several ranks: the `mpiexec` (Hydra) of the `mpich` wheel
    beside this Python, which is the MPI liblammps and mpi4py load; inside a SLURM
    allocation Hydra starts its ranks through SLURM itself.  `mpiexec` on PATH otherwise."""
    exe = Path(sys.executable).with_name("mpiexec")
    return str(exe) if exe.exists() else "mpiexec"
