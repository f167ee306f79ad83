"""The package's floor plan, enforced: the layer contracts of pyproject.toml, a Snakefile
that parses without an engine, and stage code versions that follow what the code does,
not where its files sit."""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "workflow" / "chuteflow"
BIN = Path(sys.executable).parent


def test_every_room_imports_only_the_rooms_below_it():
    res = subprocess.run([str(BIN / "lint-imports"), "--no-cache"], cwd=ROOT,
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "0 broken" in res.stdout


def test_a_broken_layer_is_caught(tmp_path):
    """The contracts can fail: an engine that imports the driver above it breaks them."""
    copy = tmp_path / "workflow" / "chuteflow"
    shutil.copytree(PKG, copy, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    guards = copy / "engines" / "guards.py"
    guards.write_text(guards.read_text() + "\nfrom ..simulate import driver  # noqa\n")
    env = {**os.environ, "PYTHONPATH": str(tmp_path / "workflow")}
    res = subprocess.run([str(BIN / "lint-imports"), "--no-cache"], cwd=tmp_path,
                         capture_output=True, text=True, env=env)
    assert res.returncode != 0
    assert "chuteflow.engines.guards -> chuteflow.simulate.driver" in res.stdout


def _snakefile_imports() -> str:
    """The top-level Python imports of the Snakefile and every rule file."""
    lines = []
    for f in [ROOT / "Snakefile", *sorted((ROOT / "workflow" / "rules").glob("*.smk"))]:
        text = f.read_text()
        lines += [m.group(0) for m in re.finditer(
            r"^(?:from \S+ import \([^)]*\)|from \S+ import [^\n]+|import [^\n]+)", text, re.MULTILINE)]
    return "\n".join(lines)


def test_parsing_the_snakefile_loads_no_engine_and_no_array_library():
    code = _snakefile_imports()
    assert "chuteflow" in code
    probe = (f"import sys\n{code}\n"
             "print(' '.join(m for m in ('pymunk', 'lammps', 'numpy', 'xarray', 'scipy', "
             "'matplotlib') if m in sys.modules))")
    res = subprocess.run([sys.executable, "-c", probe], cwd=ROOT, capture_output=True,
                         text=True, env={**os.environ, "PYTHONPATH": str(ROOT / "workflow")})
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "", f"the Snakefile's imports load {res.stdout.strip()}"


def test_the_code_syntax_ignores_where_an_import_comes_from_not_what_it_brings():
    from chuteflow.core.config import code_syntax

    here = code_syntax("from .fits import fit_profile\nbeta = fit_profile(1)\n")
    assert here == code_syntax("from ..fit.fits import fit_profile\nbeta = fit_profile(1)\n")
    assert here != code_syntax("from .fits import defect_widths\nbeta = defect_widths(1)\n")


_VERSION = ("import sys; from chuteflow.core.config import code_version; "
            "print(code_version(sys.argv[1]))")


def _version(workflow_dir: Path, stage: str) -> str:
    res = subprocess.run([sys.executable, "-c", _VERSION, stage], capture_output=True,
                         text=True, env={**os.environ, "PYTHONPATH": str(workflow_dir)})
    assert res.returncode == 0, res.stderr
    return res.stdout.strip()


@pytest.mark.parametrize("stage", ["fit", "simulate"])
def test_moving_a_module_keeps_every_stage_version(tmp_path, stage):
    """fit/weights.py moved to core/weighting.py (its importers' paths rewritten): the
    stage versions do not move; a change to what it does moves the fit stage's."""
    copy = tmp_path / "chuteflow"
    shutil.copytree(PKG, copy, ignore=shutil.ignore_patterns("__pycache__"))
    before = _version(tmp_path, stage)
    (copy / "fit" / "weights.py").rename(copy / "core" / "weighting.py")
    moved = copy / "core" / "weighting.py"
    moved.write_text(moved.read_text().replace("from ..core.shearzone import",
                                               "from .shearzone import")
                     .replace("from ..core import lsq", "from . import lsq"))
    for f in copy.rglob("*.py"):
        t = f.read_text()
        new = (t.replace("from .weights import", "from ..core.weighting import")
               .replace("from ..fit.weights import", "from ..core.weighting import"))
        if new != t:
            f.write_text(new)
    assert _version(tmp_path, stage) == before
    if stage == "fit":
        moved.write_text(moved.read_text() + "\nA_NEW_CONSTANT = 1\n")
        assert _version(tmp_path, stage) != before
