"""The Python floor and the dependency declarations agree with the lock and the README."""
import ast
import importlib.metadata as md
import re
import sys
import tomllib

from conftest import ROOT
from packaging.requirements import Requirement
from packaging.specifiers import SpecifierSet
from packaging.utils import canonicalize_name

PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]


def _lock() -> dict[str, str]:
    pins = {}
    for line in (ROOT / "environment.txt").read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if not line or line.startswith("-e"):
            continue
        name, version = line.split("==")
        pins[canonicalize_name(name)] = version
    return pins


def _declared() -> list[Requirement]:
    reqs = list(PYPROJECT["dependencies"])
    for extra in PYPROJECT["optional-dependencies"].values():
        reqs += extra
    return [Requirement(r) for r in reqs]


def _floor() -> str:
    m = re.fullmatch(r">=(\d+\.\d+)", PYPROJECT["requires-python"])
    assert m, "requires-python must be a plain floor, >=X.Y"
    return m.group(1)


def test_every_locked_package_supports_the_python_floor():
    floor = _floor()
    too_new = []
    for name in _lock():
        spec = md.metadata(name).get("Requires-Python")
        if spec and not SpecifierSet(spec).contains(floor + ".0"):
            too_new.append(f"{name} needs Python {spec}")
    assert too_new == [], f"requires-python >={floor} is false: {too_new}"
    assert SpecifierSet(PYPROJECT["requires-python"]).contains(
        ".".join(map(str, sys.version_info[:3])))


def test_readme_states_the_same_floor():
    readme = (ROOT / "README.md").read_text()
    stated = set(re.findall(r"Python ≥ (\d+\.\d+)", readme))
    assert stated == {_floor()}, stated


def test_every_direct_dependency_is_pinned_in_the_lock_within_its_range():
    pins = _lock()
    for req in _declared():
        name = canonicalize_name(req.name)
        assert name in pins, f"{req} is declared in pyproject.toml but not pinned"
        assert req.specifier.contains(pins[name]), f"{req} excludes the pin {pins[name]}"


def _third_party_imports() -> set[str]:
    files = [*(ROOT / "workflow").rglob("*.py"), *(ROOT / "tests").glob("*.py")]
    local = {p.stem for p in files} | {"chuteflow", "conftest"}
    names = set()
    for path in files:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names.add(node.module.split(".")[0])
    return {n for n in names if n not in sys.stdlib_module_names and n not in local}


def test_every_imported_package_is_a_declared_dependency():
    declared = {canonicalize_name(r.name) for r in _declared()}
    dists = md.packages_distributions()
    # `packaging` comes with pytest/snakemake; it is only used by this test
    undeclared = {m: dists.get(m) for m in _third_party_imports() - {"packaging"}
                  if not {canonicalize_name(d) for d in dists.get(m, [m])} & declared}
    assert undeclared == {}, f"imported but not declared in pyproject.toml: {undeclared}"


def test_the_release_is_one_version_everywhere_and_cites_what_it_builds_on():
    """pyproject, the package, CITATION.cff and the CHANGELOG's latest release agree; the
    citation is the software's, with the paper and the engines and workflow under references."""
    import chuteflow
    import yaml

    root = ROOT
    version = re.search(r'^version = "([^"]+)"', (root / "pyproject.toml").read_text(), re.MULTILINE)[1]
    assert chuteflow.__version__ == version
    cff = yaml.safe_load((root / "CITATION.cff").read_text())
    assert cff["type"] == "software" and cff["version"] == version
    assert "preferred-citation" not in cff     # "cite this repository" gives the software
    titles = " ".join(r["title"] for r in cff["references"])
    for what in ("Stress fluctuations and shear zones", "Snakemake", "LAMMPS", "pymunk"):
        assert what in titles, what
    releases = re.findall(r"^## \[(\d+\.\d+\.\d+)\] - (\d{4}-\d\d-\d\d)$",
                          (root / "CHANGELOG.md").read_text(), re.MULTILINE)
    assert releases[0] == (version, str(cff["date-released"]))
