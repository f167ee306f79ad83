"""Run by tests/test_lammps_mpi.py on N MPI ranks (mpiexec -n N python lammps_mpi_chute.py
PACKING.nc PARAMS.json OUT.npz CHECKPOINT): the flowing 2b = 8 chute of tests/test_lammps.py
(lid 30, plate at 0.1) on one LAMMPS instance over the ranks, 3000 steps, then its whole
arrays, what each rank owns, whether every rank holds the same arrays, and a checkpoint
round trip; rank 0 saves them to OUT.npz."""
import hashlib
import json
import math
import sys

import numpy as np
from chuteflow.core.io import open_dataset
from chuteflow.engines import pymunk as dem
from chuteflow.engines.lammps import LammpsChute, LammpsNumerics
from chuteflow.simulate.mpirun import RankCheckpoint

STEPS = 3000


def flowing_chute(packing, lammps_params):
    tan = math.tan(math.radians(19.5))
    physics = dem.Physics(friction=tan, wall_friction=tan, plate_friction=tan)
    r, x = packing["radius"].values, packing["x"].values
    top = float(np.min(x - r))
    ch = LammpsChute(4.0, r, x, packing["y"].values, (1.0, 0.0), physics,
                     LammpsNumerics.from_params(lammps_params), (top - 5.0, 10.0), 0.0,
                     lid_x=top, lid_force=30.0)
    ch.set_plate_velocity(0.1)
    return ch


def digest(*arrays) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def main(packing_path, params_path, out_path, ckpt_path):
    from mpi4py import MPI

    comm = MPI.COMM_WORLD
    with open(params_path) as fh:
        ch = flowing_chute(open_dataset(packing_path), json.load(fh))
    ch.step(STEPS)
    st, ct = ch.state(), ch.contacts()
    applied = ch._grain_array("f")
    ids = np.asarray(ch._ids())
    owned = comm.allgather(int(np.sum(ids <= ch.n)))   # grains each rank owns
    same = comm.allgather(digest(*st.values(), *ct.values(), applied))
    plate, lid = ch.plate_x, ch.lid_x
    grid = np.array(ch.lmp.extract_global("procgrid"))   # ranks along x, y, z
    # checkpoint round trip on the ranks: rank 0 writes, every rank rebuilds its part
    ck = RankCheckpoint(ckpt_path, "test", comm)
    ck.save({"chute": ch})
    back = ck.load()["chute"]
    back_st = back.state()
    back_plate, back_lid = back.plate_x, back.lid_x
    back.close()
    ch.close()
    if comm.rank == 0:
        np.savez(out_path, **{f"st_{k}": v for k, v in st.items()},
                 **{f"ct_{k}": v for k, v in ct.items()},
                 **{f"back_{k}": v for k, v in back_st.items()},
                 applied=applied, mass=ch.mass, owned=np.array(owned),
                 same=np.array(len(set(same)) == 1), plate=plate, lid=lid,
                 back_plate=back_plate, back_lid=back_lid, ranks=comm.size, procgrid=grid)
    comm.Barrier()


if __name__ == "__main__":
    main(*sys.argv[1:5])
