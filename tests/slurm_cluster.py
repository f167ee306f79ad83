"""Start and stop a single-node SLURM cluster on localhost for the tests.

What works on this kind of machine is in ../shared/notes/slurm-local.md: munge with a
local key, slurm.conf in /etc/slurm with linuxproc tracking and no cgroups, no
accounting (so the executor plugin must poll with squeue), MinJobAge >= 300.
"""
import os
import shutil
import socket
import subprocess
import time
from pathlib import Path

MARK = "# written by chuteflow tests/slurm_cluster.py"
CONF = Path("/etc/slurm/slurm.conf")


def available() -> str | None:
    """None if a local cluster can be started here, else the reason it cannot."""
    for exe in ("slurmctld", "slurmd", "munged", "sbatch", "squeue"):
        if shutil.which(exe) is None:
            return f"{exe} not installed (apt-get install slurm-wlm munge; .ci/run does)"
    if os.geteuid() != 0:
        return "starting slurmctld/slurmd/munged needs root"
    if CONF.exists() and MARK not in CONF.read_text():
        return f"{CONF} exists and is not ours: not touching a real cluster's config"
    return None


def _run(*cmd, check=True):
    return subprocess.run(cmd, capture_output=True, text=True, check=check, timeout=60)


def start(workdir: Path) -> dict:
    workdir.mkdir(parents=True, exist_ok=True)
    host = socket.gethostname().split(".")[0]
    key = Path("/etc/munge/munge.key")
    if not key.exists():
        _run("mungekey", "--create")
    shutil.chown(key, "munge", "munge")
    key.chmod(0o400)
    for d in ("/run/munge", "/var/log/munge", "/var/lib/munge"):
        Path(d).mkdir(parents=True, exist_ok=True)
        shutil.chown(d, "munge", "munge")
    _run("runuser", "-u", "munge", "--", "munged", "--force", check=False)
    mem_mb = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") // 2 ** 20 - 1024
    for sub in ("state", "spool"):
        (workdir / sub).mkdir(exist_ok=True)
    CONF.parent.mkdir(parents=True, exist_ok=True)
    CONF.write_text(f"""{MARK}
ClusterName=chuteflowtest
SlurmctldHost={host}(127.0.0.1)
SlurmUser=root
AuthType=auth/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
MinJobAge=300
StateSaveLocation={workdir}/state
SlurmdSpoolDir={workdir}/spool
SlurmctldPidFile={workdir}/slurmctld.pid
SlurmdPidFile={workdir}/slurmd.pid
SlurmctldLogFile={workdir}/slurmctld.log
SlurmdLogFile={workdir}/slurmd.log
NodeName={host} NodeAddr=127.0.0.1 CPUs={os.cpu_count()} RealMemory={mem_mb} State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
""")
    _run("slurmctld")
    _run("slurmd")
    deadline = time.time() + 60
    while time.time() < deadline:
        st = _run("sinfo", "-h", "-o", "%T", check=False).stdout.strip()
        if st.startswith(("idle", "mix")):
            return {"workdir": workdir, "host": host}
        time.sleep(1)
    raise RuntimeError(f"SLURM node never became idle (sinfo: {st!r}); see {workdir}/*.log")


def stop(info: dict) -> None:
    wd = info["workdir"]
    for pidfile in (wd / "slurmd.pid", wd / "slurmctld.pid", Path("/run/munge/munged.pid")):
        try:
            os.kill(int(pidfile.read_text().strip()), 15)
        except (OSError, ValueError):
            pass
    time.sleep(1)
    if CONF.exists() and MARK in CONF.read_text():
        CONF.unlink()
