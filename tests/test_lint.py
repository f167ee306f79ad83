"""Linters as tests (run by CI through the README's test command): ruff, snakefmt and
snakemake --lint."""
import re
import subprocess
import sys
from pathlib import Path

from conftest import ROOT, copy_workflow, snakemake_bin

# Deployment is the exact pip lock (environment.txt), not conda or containers: this one
# snakemake lint is a deliberate choice, every other lint fails the test.
ACCEPTED_LINTS = {"Specify a conda environment or container for each rule."}


def test_ruff_is_clean():
    ruff = Path(sys.executable).with_name("ruff")
    res = subprocess.run([str(ruff), "check", "--no-cache", "."], cwd=ROOT, capture_output=True,
                         text=True, timeout=120)
    assert res.returncode == 0, res.stdout + res.stderr


def test_snakemake_lint_finds_nothing_but_the_accepted(tmp_path):
    wd = copy_workflow(tmp_path)
    res = subprocess.run([snakemake_bin(), "--lint", "--configfile", "config/smoke.yaml"],
                         cwd=wd, capture_output=True, text=True, timeout=300)
    out = res.stdout + res.stderr
    assert "Lints for rule" in out or res.returncode == 0, out   # the linter really ran
    found = set(re.findall(r"^\s*\* (.+?):?$", out, re.MULTILINE))
    assert found <= ACCEPTED_LINTS, f"new snakemake lints: {found - ACCEPTED_LINTS}\n{out[-4000:]}"
    assert "Lints for snakefile" not in out, out   # e.g. mixed rules and functions


def test_snakefmt_is_clean():
    snakefmt = Path(sys.executable).with_name("snakefmt")
    res = subprocess.run([str(snakefmt), "--check", "Snakefile", "workflow/rules"], cwd=ROOT,
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stdout + res.stderr   # 1: would reformat, 2+: cannot parse


def test_the_package_keeps_the_house_limits():
    """No package module above 500 lines and no function above 60 (docstring included):
    each module one idea, each function one step a newcomer can read."""
    import ast

    too_long = []
    for path in sorted((ROOT / "workflow" / "chuteflow").rglob("*.py")):
        text = path.read_text()
        rel = path.relative_to(ROOT)
        if text.count("\n") > 500:
            too_long.append(f"{rel}: {text.count(chr(10))} lines")
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                if n > 60:
                    too_long.append(f"{rel}:{node.lineno} {node.name}: {n} lines")
    assert not too_long, "over the house limits:\n" + "\n".join(too_long)
