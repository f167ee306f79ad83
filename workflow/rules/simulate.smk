rule simulate:
    """Plate-driven DEM run of one scene until steady state plus the measured windows."""
    input:
        packing=simulate_packing,
    output:
        f"{RESULTS}runs/{{scene}}.nc",
    log:
        f"{RESULTS}logs/simulate/{{scene}}.log",
    benchmark:
        f"{RESULTS}benchmarks/simulate/{{scene}}.tsv"
    wildcard_constraints:
        scene=ENDED_SCENE_PATTERN,
    # Chipmunk's threaded solver (simulate.numerics.threads: 2) uses a second core; a LAMMPS
    # run on simulate.lammps.ranks MPI ranks one core a rank (simulate_threads)
    threads: simulate_threads
    resources:
        # sized from the run's grains and steps (resources.simulate_runtime_minutes): on the
        # default config 30 min (the floor) to 130 min for lid scenes, ~4-5 h for a full column
        runtime=simulate_runtime,
        # every rank holds the whole run's records
        mem_mb=simulate_mem_mb,
        # a run on N > 1 ranks is an MPI job (N tasks of one core: the SLURM executor asks
        # sbatch for --ntasks=N --cpus-per-task=1) started by `mpi`; unset otherwise
        tasks=simulate_tasks,
        mpi=simulate_mpi,
        cpus_per_task=simulate_cpus_per_task,
    params:
        cfg=simulate_params,
        code=simulate_code,
    script:
        SIMULATE_SCRIPT


rule simulate_periodic:
    """The fully developed column of one periodic scene (LAMMPS; no packing): the walls'
    servo settles, then the measured windows (chuteflow.simulate.periodic)."""
    output:
        f"{RESULTS}runs/{{scene}}.nc",
    log:
        f"{RESULTS}logs/simulate/{{scene}}.log",
    benchmark:
        f"{RESULTS}benchmarks/simulate/{{scene}}.tsv"
    wildcard_constraints:
        scene=PERIODIC_SCENE_PATTERN,
    threads: 1
    resources:
        runtime=simulate_runtime,
        mem_mb=simulate_mem_mb,
    params:
        cfg=simulate_params,
        code=simulate_code,
    script:
        "../scripts/simulate_periodic.py"
