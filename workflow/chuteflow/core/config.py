"""Config checks beyond the JSON schema, scene lists, and per-stage code versions."""
from __future__ import annotations

import ast
import functools
import hashlib
import math
import re
from pathlib import Path

from .scene import WINDOW_STRIDE, Scene, fmt_num, scenes_from_config


class ConfigError(ValueError):
    pass


def key_sorted(value):
    """A config with every mapping's keys in sorted order (lists keep theirs): Snakemake
    compares a rule's params as written, so two overlays that set the same values in another
    order must rerun nothing."""
    if isinstance(value, dict):
        return {k: key_sorted(value[k]) for k in sorted(value)}
    if isinstance(value, list):
        return [key_sorted(v) for v in value]
    return value


def merge(base: dict, over: dict) -> dict:
    """Snakemake's --configfile merge: nested dictionaries update key by key, anything else
    in `over` replaces the base's value."""
    out = dict(base)
    for k, v in over.items():
        out[k] = merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


# The module each stage runs (its scripts call it); its results depend on that module and
# every package module it imports, directly or not (STAGE_MODULES, derived from the
# imports), so a change to one reruns that stage and everything downstream, nothing
# upstream.  The profile, fit, model and ngf entries are their I/O edges in stages/, which
# import the science module and stages/_edge.py.  io and config are plumbing (file
# writing, checks) and never rerun anything.
STAGE_ENTRY = {
    "pack": "simulate/pack.py", "simulate": "simulate/__init__.py",
    "simulate_periodic": "simulate/periodic.py",
    "profile": "stages/profile.py", "fit": "stages/fit.py", "model": "stages/model.py",
    "ngf": "stages/ngf.py", "figures": "figures/stage.py", "claims": "claims/stage.py",
    "tables": "stages/tables.py",
    "tradeoff_run": "tradeoff/run.py", "tradeoff": "tradeoff/analysis.py",
    "reanalyse": "stages/reanalyse.py",
}
PLUMBING = ("core/io.py", "core/config.py", "pipeline/resources.py", "__init__.py",
            "__main__.py")
_HERE = Path(__file__).resolve().parent.parent   # the package root


def _module_file(base: Path, dotted: str) -> str | None:
    """The package file (relative to the package root) of `dotted` below `base`."""
    path = base.joinpath(*dotted.split("."))
    for cand in (path.with_suffix(".py"), path / "__init__.py"):
        if cand.exists():
            return cand.relative_to(_HERE).as_posix()
    return None


def _stamp(name: str) -> tuple[int, int]:
    """What says a package file changed (its parse is cached on it, so that a Snakefile's
    18 code versions parse each file once, not 274 times, and an edit is still seen)."""
    st = (_HERE / name).stat()
    return st.st_mtime_ns, st.st_size


@functools.cache
def _relative_imports(name: str, stamp: tuple[int, int]) -> tuple[tuple[int, str], ...]:
    """(level, dotted target) of every relative import in package file `name`."""
    out = []
    for node in ast.walk(ast.parse((_HERE / name).read_text())):
        if not (isinstance(node, ast.ImportFrom) and node.level >= 1):
            continue
        targets = ([node.module] if node.module else []) + (
            [f"{node.module}.{a.name}" if node.module else a.name for a in node.names])
        out += [(node.level, t) for t in targets]
    return tuple(out)


def package_imports(module: str) -> set[str]:
    """Package modules (paths below the package root, e.g. `dem.py`, `simulate/lid.py`)
    that `module` imports, transitively, itself included (relative imports at any level)."""
    seen, todo = set(), [module]
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        if name in PLUMBING and name != module:
            continue  # plumbing reruns nothing, and neither does what it imports
        here = (_HERE / name).parent
        for level, t in _relative_imports(name, _stamp(name)):
            base = here
            for _ in range(level - 1):
                base = base.parent
            f = _module_file(base, t)
            if f is not None and f not in seen:
                todo.append(f)
    return seen


STAGE_MODULES = {stage: tuple(sorted(package_imports(entry) - set(PLUMBING)))
                 for stage, entry in STAGE_ENTRY.items()}


def code_syntax(source: str) -> str:
    """The module's syntax tree without docstrings (comments are not in the tree) and
    without the package paths of its relative imports (the imported names stay): what the
    code does, not what its prose says or where its files sit, so a docstring edit or a
    module's move reruns nothing (what an import brings in is hashed as its own module)."""
    tree = ast.parse(source)
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level >= 1:
            node.module, node.level = None, 1
        body = getattr(node, "body", None)
        if (isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))
                and body and isinstance(body[0], ast.Expr)
                and isinstance(body[0].value, ast.Constant)
                and isinstance(body[0].value.value, str)):
            node.body = body[1:] or [ast.Pass()]
    return ast.dump(tree, annotate_fields=False, include_attributes=False)


# Modules only one DEM engine runs: a pymunk run's code version leaves the LAMMPS engine out
# (the driver imports it only for `simulate.engine: lammps`), so editing it reruns no pymunk run.
ENGINE_ONLY = {"lammps": "engines/lammps/"}
# ... and what a LAMMPS run on several ranks executes beside the driver
ENGINE_EXTRA = {"lammps": "simulate/mpirun.py"}


def engine_modules(stage: str, engine: str = "pymunk") -> tuple[str, ...]:
    """The modules of `stage` a run with `engine` executes."""
    other = tuple(pfx for e, pfx in ENGINE_ONLY.items() if e != engine)
    mods = set(STAGE_MODULES[stage])
    if stage == "simulate" and engine in ENGINE_EXTRA:
        mods |= package_imports(ENGINE_EXTRA[engine]) - set(PLUMBING)
    return tuple(sorted(m for m in mods if not m.startswith(other)))


def code_version(stage: str, engine: str = "pymunk") -> str:
    """Hash of the syntax trees (code_syntax) of the modules `stage` runs (with `engine`,
    for the DEM stages), in the order of their own hashes, not of their paths: moving a
    module keeps every version."""
    h = hashlib.sha256()
    digests = (_module_digest(name, _stamp(name)) for name in engine_modules(stage, engine))
    for digest in sorted(d for d in digests if d not in _EMPTY):
        h.update(digest.encode())
    return h.hexdigest()[:16]


@functools.cache
def _module_digest(name: str, stamp: tuple[int, int]) -> str:
    return _digest((_HERE / name).read_text())


def _digest(source: str) -> str:
    return hashlib.sha256(code_syntax(source).encode()).hexdigest()


# a package's __init__ with no code (a docstring at most) does nothing: whether an import
# passes through it must not move a version
_EMPTY = {_digest(""), _digest('"""doc"""')}


def ngf_rheology_input(config: dict) -> list[str]:
    """The material-measurement file the NGF stage reads (ngf.parameters: measured)."""
    ng = config["ngf"]
    return [ng["rheology"]] if ng.get("parameters", "fit") == "measured" else []


def results_root(config: dict) -> str:
    """The results root of a run: results/, or results/<run_name>/ for a named preset
    (PyPSA-Eur's `run: name`), so that presets do not overwrite one another."""
    name = config.get("run_name") or ""
    if "/" in name or name in (".", ".."):
        raise ConfigError(f"run_name must be a plain folder name (letters, digits, _ . -), "
                          f"got {name!r}")
    return f"results/{name}/" if name else "results/"


def _check_wall(ph: dict) -> None:
    wall = ph.get("wall") or {}
    d_rod = wall.get("rod_diameter", 1.0)
    spacing = wall.get("rod_spacing", d_rod)
    if wall.get("kind", "rods") != "rods":
        return
    if spacing < d_rod:
        raise ConfigError(f"physics.wall.rod_spacing = {spacing:g} is below "
                          f"physics.wall.rod_diameter = {d_rod:g}: the rods would overlap")
    if spacing - d_rod >= min(ph["grain_diameters"]):
        raise ConfigError(
            f"physics.wall.rod_spacing = {spacing:g} leaves gaps of {spacing - d_rod:g} d "
            f"between rods, not below the smallest grain "
            f"({min(ph['grain_diameters']):g} d): grains would leave through the walls")


def _check_ngf(ng: dict) -> None:
    if ng.get("parameters", "fit") != "measured":
        return
    path = ng.get("rheology")
    if not path or not Path(path).is_file():
        raise ConfigError(
            f"ngf.parameters: measured needs ngf.rheology to name the material's "
            f"measured mu_s and A (a netCDF file such as data/rheology.nc, written by "
            f"studies/rheology/analyse.py); got {path!r}, which is not a file")


def _check_wide(sim: dict) -> None:
    if "plate_speed" in (sim.get("wide_numerics") or {}):
        raise ConfigError(
            "simulate.wide_numerics.plate_speed is not a key: a fixed wide-bin speed would "
            "replace an overlay's simulate.plate_speed without a word; set "
            "simulate.wide_numerics.plate_speed_scale (wide bins run at that x "
            "simulate.plate_speed; 1 for one speed at every width)")


def _check_periodic(config: dict) -> None:
    """What the periodic column (scenes.column: periodic) cannot run, refused by key."""
    sc, sim = config["scenes"], config["simulate"]
    if sc.get("column") != "periodic":
        return
    if sim.get("engine", "pymunk") != "lammps":
        raise ConfigError(
            "scenes.column: periodic runs on simulate.engine: lammps only (LAMMPS' periodic "
            f"boundaries; pymunk's Chipmunk has none), got simulate.engine: "
            f"{sim.get('engine', 'pymunk')}")
    if any(float(t) != 0.0 for t in sc.get("tilts", [])):
        raise ConfigError(
            f"scenes.tilts = {sc['tilts']}: the periodic column runs vertical bins only "
            "(across a tilted bin gravity loads one wall more than the other, which the walls' "
            "one load servo cannot hold); set scenes.tilts: [] or run tilts with column: lid")
    if sc.get("blocked_widths"):
        raise ConfigError("scenes.blocked_widths: the periodic column runs free rotation only; "
                          "set scenes.blocked_widths: []")
    if (config["physics"].get("wall") or {}).get("kind", "rods") != "rods":
        raise ConfigError("physics.wall.kind: the periodic column's walls are rows of rods")
    q = sim.get("periodic")
    if not q:
        raise ConfigError("scenes.column: periodic needs the simulate.periodic section")
    wall = config["physics"].get("wall") or {}
    spacing = float(wall.get("rod_spacing") or wall.get("rod_diameter", 1.0))
    length = q.get("length")
    if length is not None:
        if length < max(sc["widths"]):
            raise ConfigError(
                f"simulate.periodic.length = {length:g} is below the widest bin 2b = "
                f"{max(sc['widths']):g} of scenes.widths: a period shorter than the channel "
                "cuts the arches that span it (null: max(2b, min_length) for each width)")
        if abs(length / spacing - round(length / spacing)) > 1e-9:
            raise ConfigError(f"simulate.periodic.length = {length:g} must be a whole number of "
                              f"rods (physics.wall.rod_spacing = {spacing:g})")


def check(config: dict) -> None:
    """Cross-key checks the schema cannot express; messages name the keys."""
    sc, ph, mo = config["scenes"], config["physics"], config["model"]
    d_large = max(ph["grain_diameters"])
    for key in ("widths", "blocked_widths"):
        for w in sc.get(key, []):
            if w < 3 * d_large:
                raise ConfigError(
                    f"scenes.{key}: width 2b = {w:g} is impossible geometry — it must be at "
                    f"least 3 large grains (3 x physics.grain_diameters max = {3 * d_large:g})")
    m = sc.get("blocked_margin_widths")
    if m is not None and not (re.fullmatch(r"\d+(\.\d+)?", fmt_num(m))
                              and float(fmt_num(m)) == float(m)):
        raise ConfigError(f"scenes.blocked_margin_widths = {m!r} must be a plain decimal "
                          "(e.g. 1 or 1.5): it names the blocked scene's packings")
    if sc.get("tilts") and sc["tilt_width"] < 3 * d_large:
        raise ConfigError(f"scenes.tilt_width = {sc['tilt_width']:g} must be >= {3 * d_large:g}")
    d = ph["grain_diameters"]
    if d[0] > d[1]:
        raise ConfigError(f"physics.grain_diameters must be [small, large], got {d}")
    limit = 90.0 - ph["wall_friction_angle_deg"]
    for t in sc.get("tilts", []):
        if t >= limit and ph["wall_friction_angle_deg"] > 0:
            raise ConfigError(
                f"scenes.tilts: tilt {t:g} deg is at or beyond the flow limit 90 - "
                f"physics.wall_friction_angle_deg = {limit:g} deg (no flow possible)")
    _check_wall(ph)
    _check_periodic(config)
    _check_ngf(config["ngf"])
    sim = config["simulate"]
    _check_wide(sim)
    if sim["max_travel"] < sim["min_travel"] + sim["window_travel"] * sim["measure_windows"]:
        raise ConfigError(
            "simulate.max_travel must be >= simulate.min_travel + window_travel x "
            f"measure_windows = {sim['min_travel'] + sim['window_travel'] * sim['measure_windows']:g}")
    if sim["steady_loss_tol"] < sim["steady_flux_tol"]:
        raise ConfigError("simulate.steady_loss_tol must be >= simulate.steady_flux_tol "
                          "(a window within the onset tolerance cannot count as lost)")
    if sim["max_travel"] / sim["window_travel"] >= WINDOW_STRIDE:
        raise ConfigError(f"simulate.max_travel / simulate.window_travel must be below "
                          f"{WINDOW_STRIDE} windows per run")
    if sim["window_travel"] < 2 * sim["sample_travel"]:
        raise ConfigError("simulate.window_travel must hold at least two samples "
                          "(>= 2 x simulate.sample_travel)")
    pk = config["pack"]
    if pk["loose_fraction"] >= pk["packed_fraction"]:
        raise ConfigError("pack.loose_fraction must be below pack.packed_fraction")
    if pk.get("margin_max", math.inf) < pk["margin_min"]:
        raise ConfigError(f"pack.margin_max = {pk['margin_max']:g} must be >= pack.margin_min = "
                          f"{pk['margin_min']:g}")
    groups = {scene_group(s) for s in scenes_from_config(sc)}
    cal = calibration_group(config)
    if cal not in groups:
        raise ConfigError(
            f"model.calibration_width/calibration_tilt = {mo['calibration_width']:g}/"
            f"{mo['calibration_tilt']:g} name no scene in `scenes` (have: {sorted(groups)})")
    if config["profile"]["bin_width"] > min(sc["widths"]) / 2:
        raise ConfigError("profile.bin_width must be at most half the narrowest width")


def scene_group(scene: Scene) -> str:
    """A scene without its seed: the unit that profiles and fits combine seeds over."""
    return scene.id.rsplit("_s", 1)[0]


def calibration_group(config: dict) -> str:
    mo, sc = config["model"], config["scenes"]
    return (f"w{fmt_num(mo['calibration_width'])}_t{fmt_num(mo['calibration_tilt'])}_"
            f"{sc['column']}_free")


def groups(config: dict) -> dict[str, list[Scene]]:
    out: dict[str, list[Scene]] = {}
    for s in scenes_from_config(config["scenes"]):
        out.setdefault(scene_group(s), []).append(s)
    return out


def group_scenes(groups_of: dict[str, list[Scene]], group: str, config: dict) -> list[Scene]:
    """The scenes (one per seed) of a group the config holds; a target for any other is
    refused naming what the config holds, instead of failing inside an input function."""
    if group in groups_of:
        return groups_of[group]
    sc = config["scenes"]
    raise ConfigError(
        f"{group}: no such scene group in this config. It holds widths {sc['widths']} "
        f"(tilts {sc['tilts']} at 2b = {fmt_num(sc['tilt_width'])}), seeds {sc['seeds']}, "
        f"column {sc.get('column', 'lid')}: groups {', '.join(sorted(groups_of))}. Add the "
        "width or tilt to scenes: in an overlay (--configfile ... my.yaml) to run it")


def pack_params(packing_id: str, config: dict) -> dict:
    """The pack and physics sections one packing is made with: a packing of its own margin
    (w16_lid_m1_s1) has pack.margin_widths set to it, so that the shared margin is no
    parameter of it (changing it re-packs only the packings that use it)."""
    from .scene import parse_packing_id

    _, own = parse_packing_id(packing_id)
    pk = config["pack"] if own is None else {**config["pack"], "margin_widths": own}
    return {"pack": pk, "physics": config["physics"]}


def lammps_ranks(sim: dict) -> int:
    """MPI ranks of one run with this simulate section: simulate.lammps.ranks (default 1)
    for the LAMMPS engine, always 1 for pymunk."""
    if sim.get("engine", "pymunk") != "lammps":
        return 1
    return int((sim.get("lammps") or {}).get("ranks", 1))
