"""`mpiexec -n N python -m chuteflow.simulate run SCENE PACKING.nc PARAMS.json OUT.nc`: one
LAMMPS scene run on N MPI ranks (chuteflow.simulate.mpirun)."""
import sys

if __name__ == "__main__":
    if len(sys.argv) < 2 or sys.argv[1] != "run":
        sys.exit("usage: mpiexec -n N python -m chuteflow.simulate run SCENE PACKING.nc "
                 "PARAMS.json OUT.nc")
    from .mpirun import main

    sys.exit(main(sys.argv[2:]))
