"""Studies on a public API: every study script imports chuteflow only through
`chuteflow.lab` (the study API and the lab's modules), every API name is documented, and every
study script still imports (so a move inside the package that the lab did not follow is
caught here, not in a study's next run)."""
import ast
import importlib.util
from pathlib import Path

import pytest
from conftest import ROOT

STUDIES = sorted((ROOT / "studies").rglob("*.py"))


def _chuteflow_imports(path: Path) -> list[str]:
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("chuteflow"):
            out += [node.module] if node.module != "chuteflow" else [
                f"chuteflow.{a.name}" for a in node.names]
        elif isinstance(node, ast.Import):
            out += [a.name for a in node.names if a.name.startswith("chuteflow")]
    return out


@pytest.mark.parametrize("path", STUDIES, ids=[str(p.relative_to(ROOT)) for p in STUDIES])
def test_a_study_imports_chuteflow_only_through_the_lab(path):
    bad = [m for m in _chuteflow_imports(path)
           if not (m == "chuteflow.lab" or m.startswith("chuteflow.lab."))]
    assert not bad, f"{path.relative_to(ROOT)} imports {bad}: use chuteflow.lab (its API)"


def test_the_study_api_is_small_and_every_name_is_documented():
    from chuteflow import lab

    text = (ROOT / "docs" / "reference.md").read_text()
    section = text.split("## Study API", 1)[1].split("\n## ", 1)[0]
    assert 15 <= len(lab.__all__) <= 22
    for name in lab.__all__:
        assert hasattr(lab, name), name
        assert f"`{name}`" in section, f"{name}: not in docs/reference.md, Study API"


@pytest.mark.parametrize("path", STUDIES, ids=[str(p.relative_to(ROOT)) for p in STUDIES])
def test_every_study_script_imports(path):
    spec = importlib.util.spec_from_file_location(f"study_{abs(hash(path))}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)      # the scripts run only under __main__
