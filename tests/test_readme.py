"""The README's numbers come from the files and commands it names."""
import re
from pathlib import Path

from chuteflow.core.tables import readme_block, widths_table

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def test_the_widths_table_is_the_commands_output_on_the_committed_study():
    block = readme_block(README, "widths")
    assert block is not None, "README lacks the <!-- BEGIN widths --> block"
    assert block == widths_table(ROOT / "studies" / "margins"), (
        "README's widths table is stale: python -m chuteflow widths-table studies/margins")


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
