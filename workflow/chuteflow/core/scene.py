"""Scenes: what one DEM run is, how it is named, and the geometry it implies.

Channel frame: x along the channel axis pointing down the flow,
y across, walls at y = -b and y = +b.  For a bin tilted by theta from the vertical,
gravity is g (cos theta, -sin theta), so the wall at y = -b is the lower one.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, asdict

VARIANTS = ("free", "blocked")  # "blocked": grain rotation blocked (paper section IV)
# a short column under a lid, the experiment's free-surface column, or the fully developed
# column periodic along the flow (no ends: chuteflow.simulate.periodic)
COLUMNS = ("lid", "full", "periodic")
ENDED_COLUMNS = ("lid", "full")   # the columns with a plate, run from a packing

# The one definition of scene, group and packing ids: w{2b}_t{tilt}_{column}_{variant}_s{seed},
# a group without its seed, a packing w{2b}_{column}_s{seed} (w{2b}_{column}_m{margin}_s{seed}
# for a scene whose band sits at its own margin_widths from the ends).  Scene.parse uses the
# named fields; the Snakemake wildcard constraints use the same patterns without names.
_NUM = r"\d+(?:\.\d+)?"
_COLUMN = rf"(?P<column>{'|'.join(COLUMNS)})"
_GROUP_FIELDS = (rf"w(?P<width>{_NUM})_t(?P<tilt>{_NUM})_{_COLUMN}"
                 rf"_(?P<variant>{'|'.join(VARIANTS)})")
_SEED = r"_s(?P<seed>\d+)"
_SCENE_RE = re.compile(rf"^{_GROUP_FIELDS}{_SEED}$")


def _unnamed(pattern: str) -> str:
    return re.sub(r"\(\?P<\w+>", "(?:", pattern)


GROUP_PATTERN = _unnamed(_GROUP_FIELDS)
SCENE_PATTERN = _unnamed(_GROUP_FIELDS + _SEED)
# the scenes of each simulate rule: from a packing (plate, lid or free surface), or periodic
ENDED_SCENE_PATTERN = SCENE_PATTERN.replace("|".join(COLUMNS), "|".join(ENDED_COLUMNS))
PERIODIC_SCENE_PATTERN = SCENE_PATTERN.replace("|".join(COLUMNS), "periodic")
_PACKING_FIELDS = rf"w(?P<width>{_NUM})_{_COLUMN}(?:_m(?P<margin>{_NUM}))?{_SEED}"
_PACKING_RE = re.compile(rf"^{_PACKING_FIELDS}$")
PACKING_PATTERN = _unnamed(_PACKING_FIELDS)


class SceneError(ValueError):
    """A scene that cannot be simulated (bad name or impossible geometry)."""


def fmt_num(x: float) -> str:
    """Compact, filename-safe and round-trippable number: 16 -> '16', 59.2 -> '59.2'."""
    return f"{float(x):g}"


@dataclass(frozen=True)
class Scene:
    width: float          # 2b, inner gap between the two layers of wall rods, in d
    tilt_deg: float       # theta, tilt of the bin from the vertical
    seed: int
    variant: str = "free"
    column: str = "lid"

    def __post_init__(self):
        if not (self.width > 0):
            raise SceneError(f"scene width 2b must be > 0, got {self.width}")
        if not (0.0 <= self.tilt_deg < 90.0):
            raise SceneError(f"scene tilt_deg must be in [0, 90), got {self.tilt_deg}")
        if self.variant not in VARIANTS:
            raise SceneError(f"scene variant must be one of {VARIANTS}, got {self.variant!r}")
        if self.column not in COLUMNS:
            raise SceneError(f"scene column must be one of {COLUMNS}, got {self.column!r}")

    @property
    def half_width(self) -> float:
        return 0.5 * self.width

    @property
    def id(self) -> str:
        return (f"w{fmt_num(self.width)}_t{fmt_num(self.tilt_deg)}_{self.column}"
                f"_{self.variant}_s{self.seed}")

    @property
    def packing_id(self) -> str:
        """The packing shared by every tilt and variant of a width, column and seed (a scene
        with margins of its own has its own: `packing_id` below)."""
        return f"w{fmt_num(self.width)}_{self.column}_s{self.seed}"

    @property
    def gravity(self) -> tuple[float, float]:
        t = math.radians(self.tilt_deg)
        return (math.cos(t), -math.sin(t))

    @classmethod
    def parse(cls, scene_id: str) -> "Scene":
        m = _SCENE_RE.match(scene_id)
        if not m:
            raise SceneError(
                f"scene name {scene_id!r} does not match "
                f"w<2b>_t<tilt>_<{'|'.join(COLUMNS)}>_<free|blocked>_s<seed>, e.g. "
                "w16_t0_lid_free_s1")
        return cls(width=float(m["width"]), tilt_deg=float(m["tilt"]), seed=int(m["seed"]),
                   variant=m["variant"], column=m["column"])

    def as_dict(self) -> dict:
        d = asdict(self)
        d["id"] = self.id
        d["half_width"] = self.half_width
        return d


def own_margin_widths(scene: Scene, scenes_cfg: dict) -> float | None:
    """The band's distance from the ends (in 2b) of a scene that has its own, or None.

    Only rotation-blocked scenes have one (`scenes.blocked_margin_widths`): with rotation
    blocked the 2b = 16 column arches and jams with the band 2 x 2b from the ends, and runs
    with it 2b from them (studies/blocked/)."""
    m = scenes_cfg.get("blocked_margin_widths")
    return None if scene.variant != "blocked" or m is None else float(m)


def packing_id(scene: Scene, scenes_cfg: dict) -> str:
    """The packing a scene starts from: its width's, column's and seed's (Scene.packing_id),
    or, where the scene has its own margins, one of its own: w{2b}_{column}_m{margin}_s{seed}."""
    m = own_margin_widths(scene, scenes_cfg)
    if m is None:
        return scene.packing_id
    return f"w{fmt_num(scene.width)}_{scene.column}_m{fmt_num(m)}_s{scene.seed}"


def parse_packing_id(pid: str) -> tuple[Scene, float | None]:
    """A representative (vertical, free) Scene of a packing id and its own margin_widths
    (None: the pack section's)."""
    m = _PACKING_RE.match(pid)
    if not m:
        raise SceneError(f"packing name {pid!r} does not match w<2b>_<lid|full>[_m<margin>]"
                         "_s<seed>, e.g. w16_lid_s1 or w16_lid_m1_s1")
    scene = Scene(float(m["width"]), 0.0, int(m["seed"]), "free", m["column"])
    return scene, (None if m["margin"] is None else float(m["margin"]))


def scenes_from_config(scenes_cfg: dict) -> list[Scene]:
    """Expand the `scenes` config section into the list of scenes to run.

    Vertical bins of every width; tilted bins at `tilt_width`; every seed; plus
    the optional rotation-blocked variant scenes.
    """
    column = scenes_cfg["column"]
    seeds = scenes_cfg["seeds"]
    out: list[Scene] = []
    for w in scenes_cfg["widths"]:
        for s in seeds:
            out.append(Scene(w, 0.0, s, "free", column))
    for t in scenes_cfg.get("tilts", []):
        if float(t) == 0.0 and scenes_cfg["tilt_width"] in scenes_cfg["widths"]:
            continue
        for s in seeds:
            out.append(Scene(scenes_cfg["tilt_width"], float(t), s, "free", column))
    for w in scenes_cfg.get("blocked_widths", []):
        for s in seeds:
            out.append(Scene(w, 0.0, s, "blocked", column))
    ids = [sc.id for sc in out]
    return [sc for i, sc in enumerate(out) if sc.id not in ids[:i]]


def shape_friction(contact_mu: float, partner_shape_friction: float) -> float:
    """Shape friction that makes the *contact* coefficient equal `contact_mu`.

    pymunk (Chipmunk) uses the product of the two shapes' friction values for a
    contact, so a grain shape carries sqrt(mu_gg) and every other shape carries
    mu_contact / sqrt(mu_gg).
    """
    if partner_shape_friction <= 0:
        if contact_mu > 0:
            raise SceneError("grain-grain friction must be > 0 to set other contact frictions")
        return 0.0
    return contact_mu / partner_shape_friction


def wall_rod_positions(half_width: float, x_min: float, x_max: float,
                       rod_diameter: float = 1.0, rod_spacing: float | None = None):
    """Centres of the wall rods, `rod_spacing` apart along x (touching by default): two
    rows whose inner edges are at y = -b, +b."""
    import numpy as np

    step = rod_diameter if rod_spacing is None else rod_spacing
    xs = np.arange(math.floor(x_min), math.ceil(x_max) + step, step)
    yc = half_width + 0.5 * rod_diameter
    return xs, yc


# --- the simulate section one scene runs with (imported by the Snakefile: no pymunk) ---
WIDE_ONLY = ("plate_speed_scale",)   # wide_numerics keys that are not numerics


def wide_plate_speed(sim: dict, width: float) -> float:
    """The plate speed a bin 2b = width runs at: simulate.plate_speed, times
    wide_numerics.plate_speed_scale in wide bins, so an overlay's plate speed reaches
    every width in the same proportion."""
    wide = sim.get("wide_numerics")
    v = float(sim["plate_speed"])
    if wide and width >= wide["min_width"]:
        return v * float(wide.get("plate_speed_scale", 1.0))
    return v



def lammps_tier(tiers: list[dict], width: float) -> dict:
    """The LAMMPS overrides (kn, dt) of a bin 2b = width: the tier of the largest
    min_width <= width, without min_width; {} below every tier."""
    best = max((t for t in tiers if width >= t["min_width"]), key=lambda t: t["min_width"],
               default={})
    return {k: v for k, v in best.items() if k != "min_width"}


def scene_params(sim: dict, width: float, n_seeds: int = 1, column: str = "lid") -> dict:
    """The simulate section one scene runs with: wide bins (2b >= wide_numerics.min_width)
    take `wide_numerics` over `numerics` (the lid stress grows with b, so contacts need a
    smaller dt, and the same inertial number allows a faster plate): their plate runs at
    `plate_speed_scale` x `plate_speed` (wide_plate_speed).  Free-surface columns then take `full_numerics` (their start,
    the whole column set moving at once, overlaps more).  The `wide_numerics` and
    `full_numerics` keys themselves are dropped, so a change to one reruns only the scenes
    it applies to; so are `lammps` and `lammps_wide` unless `engine` is lammps, whose scenes
    take the `lammps_wide` tier of the largest min_width <= 2b over `lammps` (soft contacts
    overlap by stress / kn, and the stress grows with b: wider bins need a stiffer contact
    and, as kn^-1/2, a shorter step)."""
    out = {k: v for k, v in sim.items()
           if k not in ("wide_numerics", "full_numerics", "lammps_wide")}
    if column != "periodic":
        out.pop("periodic", None)  # its settings rerun only periodic scenes
    if sim.get("engine", "pymunk") != "lammps":
        out.pop("lammps", None)  # a change to the LAMMPS settings reruns only LAMMPS scenes
    else:
        tier = lammps_tier(sim.get("lammps_wide") or [], width)
        if tier:
            out["lammps"] = {**out["lammps"], **tier}
    wide = sim.get("wide_numerics")
    if wide and width >= wide["min_width"]:
        out["numerics"] = {**out["numerics"],
                           **{k: v for k, v in wide.items()
                              if k != "min_width" and k not in WIDE_ONLY}}
        out["plate_speed"] = wide_plate_speed(sim, width)
    full = sim.get("full_numerics")
    if full and column == "full":
        out["numerics"] = {**out["numerics"], **full}
    prec = out.get("precision")
    if prec and (prec.get("beta_se", 0) > 0 or prec.get("u_se", 0) > 0):
        # each of n independent seeds needs sqrt(n) x the combined standard error
        share = math.sqrt(max(int(n_seeds), 1))
        out["precision"] = {**prec, "run_beta_se": prec["beta_se"] * share,
                            "run_u_se": prec["u_se"] * share, "n_seeds": int(n_seeds)}
    return out


# Combined profiles number windows WINDOW_STRIDE x (run index) + (window of that run):
# unique as long as no run measures more windows (max_travel / window_travel < 1000).
WINDOW_STRIDE = 1000
