"""The README's numbers come from the files and commands it names."""
import re
from pathlib import Path

from chuteflow.core.tables import readme_block, widths_table

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
RESULTS = (ROOT / "docs" / "results.md").read_text()


def test_the_widths_table_is_the_commands_output_on_the_committed_study():
    block = readme_block(RESULTS, "widths")
    assert block is not None, "docs/results.md lacks the <!-- BEGIN widths --> block"
    assert block == widths_table(ROOT / "studies" / "margins"), (
        "docs/results.md's widths table is stale: "
        "python -m chuteflow widths-table studies/margins")
    # the headline sentence quotes the table's ends
    rows = {r.split("|")[1].strip(): r.split("|")[3].strip() for r in block.splitlines()[2:]}
    assert f"{rows['10']} d at 2b = 10 to {rows['44']} d at 2b = 44" in " ".join(README.split())


def test_the_preset_costs_are_those_of_the_presets_table():
    """Every cost the README's presets table states for a measured preset is in the table
    `python -m chuteflow presets-table` wrote (studies/speed/presets.md)."""
    made = (ROOT / "studies" / "speed" / "presets.md").read_text()
    section = README.split("## Presets", 1)[1].split("\n## ", 1)[0]
    for row in section.splitlines():
        if row.startswith(("| `draft.yaml`", "| default")):
            for number in re.findall(r"\d+\.\d+ core-hours|\d+ min \d+ s", row):
                value = number.split(" core-hours")[0]
                assert value in made, f"README states {number!r}, presets.md does not"


def test_the_readme_commands_are_the_ones_ci_runs():
    ci = (ROOT / ".ci" / "run").read_text()
    assert "pip install -q -r environment.txt" in ci and ".venv/bin/python -m pytest" in ci
    assert ".venv/bin/pip install -r environment.txt" in README
    assert ".venv/bin/python -m pytest" in README


def test_every_file_the_readme_links_exists():
    for link in re.findall(r"\]\(((?!http)[^)#]+)\)", README):
        assert (ROOT / link).exists(), f"README links to {link}, which does not exist"


def test_the_quick_start_is_set_up_smoke_report_tests_full_in_that_order():
    block = README.split("## Quick start", 1)[1].split("```bash", 1)[1].split("```", 1)[0]
    cmds = [ln.split("#")[0].strip() for ln in block.strip().splitlines()]
    assert cmds == [
        "python3 -m venv .venv && .venv/bin/pip install -r environment.txt",
        ".venv/bin/snakemake --cores 2 --configfile config/smoke.yaml",
        ".venv/bin/snakemake --configfile config/smoke.yaml --report results/report.html",
        ".venv/bin/python -m pytest",
        ".venv/bin/snakemake --cores 2"]


def test_the_overlay_recipe_runs_as_written(tmp_path):
    """The recipe's overlay, written where the README writes it, and its one-figure target:
    Snakemake accepts both and plans exactly the jobs that figure needs."""
    import subprocess
    import sys

    recipe = README.split("**Change one parameter", 1)[1].split("```bash", 1)[1].split("```")[0]
    overlay = recipe.split("<<'YAML'\n", 1)[1].split("\nYAML\n", 1)[0]
    (tmp_path / "my_walls.yaml").write_text(overlay + "\n")
    line = next(ln for ln in recipe.splitlines() if "fig05_velocity.png" in ln)
    args = line.split("#")[0].split()[1:]        # after .venv/bin/snakemake
    args = [str(tmp_path / a) if a == "my_walls.yaml" else a for a in args]
    snakemake = Path(sys.executable).parent / "snakemake"
    res = subprocess.run([str(snakemake), *args, "-n", "--nolock"], cwd=ROOT,
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    for job in ("pack", "simulate", "profile", "fit_scene", "figure"):
        assert f"\n{job} " in res.stdout, job
    assert "results/walls10/figures/fig05_velocity.png" in res.stdout
    assert "claims" not in res.stdout.split("Job stats", 1)[1].split("Reasons", 1)[0]


DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")),
        *sorted((ROOT / "config").glob("*.yaml")), ROOT / "config" / "schema" / "config.schema.yaml"]
# a repository path as docs and config comments name it: studies/..., docs/..., data/..., config/...
PATH = re.compile(r"(?<![\w/.-])((?:studies|docs|data|config)/[\w./-]*[\w])")


def _anchors(md: Path) -> set[str]:
    """GitHub's anchors of a markdown file's headings."""
    out = set()
    for line in md.read_text().splitlines():
        if line.startswith("#"):
            text = line.lstrip("#").strip().lower()
            out.add(re.sub(r"[^\w\- ]", "", text).replace(" ", "-"))
    return out


def test_every_path_and_anchor_a_doc_or_config_names_exists():
    missing = []
    for doc in DOCS:
        text = doc.read_text()
        base = doc.parent
        for link in re.findall(r"\]\(((?!http)[^)\s]+)\)", text):
            path, _, anchor = link.partition("#")
            target = (base / path).resolve() if path else doc
            if not target.exists():
                missing.append(f"{doc.relative_to(ROOT)}: link {link}")
            elif anchor and target.suffix == ".md" and anchor not in _anchors(target):
                missing.append(f"{doc.relative_to(ROOT)}: anchor {link}")
        for path in PATH.findall(text):
            if "<" in path or "*" in path or path.endswith((".", "/")):
                continue
            if not ((ROOT / path).exists() or (ROOT / path).with_suffix("").exists()):
                missing.append(f"{doc.relative_to(ROOT)}: path {path}")
    assert not missing, "dead references:\n" + "\n".join(missing)
