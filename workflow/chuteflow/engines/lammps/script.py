"""The LAMMPS input of a chute, as pure functions: bodies (rods, plate, lid) as arrays and
the commands as strings.

Atom types: 1 grains (ids 1..n in grain order), 2 wall rods, 3 plate, 4 lid.  Rods, plate
and lid are particles: the rods are ours already (touching disks of diameter 1); the plate
and the lid are rows of small disks (diameter `FLAT_D`, centres `FLAT_D / 2` apart, so the
bumps are 3% of d high) rather than `fix wall/gran`, because a wall fix can neither be
pushed by a force (the lid) nor report its contacts through `compute pair/local` with the
grains' (one contact export for every partner, all with the same contact law).
The rods and the plate share the one `fix freeze` (pair styles then treat them as infinite
mass); the plate moves with `fix move linear`; the lid is a free row pushed by a force
(`fix aveforce`: every lid disk the same force, so the row moves as one rigid body) and held
in y (`fix setforce`), as pymunk's lid: no gravity, no rotation, frictionless.
"""
from __future__ import annotations

import math

import numpy as np

from ...core.scene import wall_rod_positions

GRAIN, ROD, PLATE_T, LID_T = 1, 2, 3, 4
FLAT_D = 0.5           # diameter of the plate's and lid's disks (d)
LID_MASS_PER_WIDTH = 0.8   # pymunk's lid: about one layer of grains, 2b x 0.8


def flat_row(half_width: float, x_centre: float) -> tuple[np.ndarray, np.ndarray]:
    """Disks spanning y = -(b + 1/2) .. b + 1/2 (pymunk's plate and lid segments), centres
    at x_centre, FLAT_D / 2 apart."""
    span = half_width + 0.5
    y = np.arange(-span, span + 1e-9, 0.5 * FLAT_D)
    return np.full(len(y), float(x_centre)), y


def wall_rows(half_width: float, wall_x_range, kind: str = "rods",
              rod_diameter: float = 1.0, rod_spacing: float = 1.0):
    """x, y and diameter of the walls' disks: the rods, or for a flat wall a row of small
    disks (FLAT_D, FLAT_D / 2 apart: bumps 3% of d high) with inner edges at y = -b, +b."""
    if kind == "flat":
        xs = np.arange(math.floor(wall_x_range[0]), math.ceil(wall_x_range[1]) + 1e-9,
                       0.5 * FLAT_D)
        yc, dia = half_width + 0.5 * FLAT_D, FLAT_D
    else:
        xs, yc = wall_rod_positions(half_width, *wall_x_range, rod_diameter, rod_spacing)
        dia = rod_diameter
    return (np.concatenate([xs, xs]),
            np.concatenate([np.full(len(xs), -yc), np.full(len(xs), yc)]), dia)


def bodies(half_width: float, wall_x_range, plate_x: float, lid_x: float | None,
           wall: dict | None = None) -> dict:
    """x, y, diameter and type of every rod, plate and lid disk (after the grains); `wall`:
    the walls' geometry (wall_rows' keyword arguments)."""
    rx, ry, rod_d = wall_rows(half_width, wall_x_range, **(wall or {}))
    # the plate's surface at plate_x, grains above it (x < plate_x); the lid's below lid_x
    px, py = flat_row(half_width, plate_x + 0.5 * FLAT_D)
    parts = [(rx, ry, rod_d, ROD), (px, py, FLAT_D, PLATE_T)]
    if lid_x is not None:
        lx, ly = flat_row(half_width, lid_x - 0.5 * FLAT_D)
        parts.append((lx, ly, FLAT_D, LID_T))
    return {"x": np.concatenate([p[0] for p in parts]),
            "y": np.concatenate([p[1] for p in parts]),
            "diameter": np.concatenate([np.full(len(p[0]), p[2]) for p in parts]),
            "type": np.concatenate([np.full(len(p[0]), p[3], np.int32) for p in parts])}


def box_commands(x_lo: float, x_hi: float, y_half: float) -> list[str]:
    """2D box, fixed in x and y (an atom leaving it is an error), periodic in z.

    x runs down the channel (gravity, plate and lid travel), y across it (the wall rods
    at +-(b + 1/2)).  On several MPI ranks (simulate.lammps.ranks) the box is cut across
    the channel only, `processors 1 * 1`: slabs side by side, each spanning the whole
    column, which the channel's mirror symmetry keeps equally loaded for as long as the
    run lasts.  Cut along x, the slabs would hold unequal parts of a column that is not
    uniform along its height, and the column moves down the box with the plate (the box
    spans the plate's whole travel), from one rank's slab into the next one's.  On one
    rank it is the single 1 x 1 x 1 grid either way."""
    return ["units lj", "dimension 2", "atom_style sphere", "atom_modify map array",
            "boundary f f p", "comm_modify vel yes", "processors 1 * 1",
            f"region box block {x_lo:.6g} {x_hi:.6g} {-y_half:.6g} {y_half:.6g} -0.5 0.5",
            "create_box 4 box"]


def material_commands(n_lid: int, half_width: float, rotation_blocked: bool,
                      rod_diameter: float = 1.0) -> list[str]:
    """Diameters of rods, plate and lid, disk masses (density/disc: m = pi r^2), groups."""
    cmds = [f"set type {ROD} diameter {rod_diameter:.10g}",
            f"set type {PLATE_T} diameter {FLAT_D:g}",
            f"set type {LID_T} diameter {FLAT_D:g}",
            "group grains type 1", f"group frozen type {ROD} {PLATE_T}",
            f"group plate type {PLATE_T}", f"group lid type {LID_T}",
            "set group grains density/disc 1.0", "set group frozen density/disc 1.0"]
    if n_lid:
        # the lid's mass (pymunk's: 2b x 0.8) shared by its disks
        area = np.pi * (0.5 * FLAT_D) ** 2
        rho = 2.0 * half_width * LID_MASS_PER_WIDTH / (n_lid * area)
        cmds.append(f"set group lid density/disc {rho:.10g}")
    return cmds


def pair_commands(friction: dict, kn: float, kt: float, gamma_n: float) -> list[str]:
    """gran/hooke/history, one sub-style per distinct friction coefficient (pair_style
    hybrid) when grain-grain, grain-rod, grain-plate and grain-lid friction differ (the lid
    is frictionless); rods, plate and lid never touch one another."""
    partner = {"grain": GRAIN, "wall": ROD, "plate": PLATE_T, "lid": LID_T}
    mus = sorted(set(friction.values()))
    law = f"gran/hooke/history {kn:.10g} {kt:.10g} {gamma_n:.10g} {0.5 * gamma_n:.10g}"
    if len(mus) == 1:
        return [f"pair_style {law} {mus[0]:.10g} 1", "pair_coeff * *"]
    cmds = ["pair_style hybrid " + " ".join(f"{law} {mu:.10g} 1" for mu in mus),
            f"pair_coeff {ROD}*{LID_T} {ROD}*{LID_T} none"]
    for key, mu in friction.items():
        cmds.append(f"pair_coeff {GRAIN} {partner[key]} gran/hooke/history "
                    f"{mus.index(mu) + 1}")
    return cmds


def neighbor_commands(skin: float) -> list[str]:
    return [f"neighbor {skin:g} bin", "neigh_modify delay 0 every 1 check yes",
            "neigh_modify exclude group frozen frozen",
            f"neigh_modify exclude type {LID_T} {ROD}",
            # the lid's disks overlap one another by half: no force between them, and no
            # cost or pair/local rows either
            f"neigh_modify exclude type {LID_T} {LID_T}",
            f"neigh_modify exclude type {LID_T} {PLATE_T}"]


def fix_commands(gravity, n_lid: int, lid_force: float, rotation_blocked: bool,
                 dt: float) -> list[str]:
    """Integration, gravity on the grains only, the lid push; enforce2d last."""
    gx, gy = float(gravity[0]), float(gravity[1])
    g = float(np.hypot(gx, gy))
    cmds = ["fix freeze frozen freeze",
            # disk inertia m r^2 / 2 (the default is a sphere's 2/5); blocked: no spin at all
            "fix integrate grains " + ("nve" if rotation_blocked else "nve/sphere disc"),
            f"fix gravity grains gravity {g:.10g} vector {gx / g:.10g} {gy / g:.10g} 0.0"]
    if n_lid:
        cmds += [lid_force_command(lid_force, n_lid), "fix lid_integrate lid nve",
                 "fix lid_push lid aveforce v_lid_push NULL NULL",
                 "fix lid_hold lid setforce NULL 0.0 NULL"]
    cmds += ["fix enforce2d all enforce2d", f"timestep {dt:.10g}",
             "thermo_modify lost error", "thermo 0",
             "compute pairs all pair/local dist fx fy p1 p2 cutoff radius",
             "compute pair_ids all property/local patom1 patom2 cutoff radius"]
    return cmds


def lid_force_command(force: float, n_lid: int) -> str:
    """The lid's push per disk (an equal-style variable, redefinable between runs)."""
    return f"variable lid_push equal {float(force) / n_lid:.12g}"


def plate_move_command(v: float) -> str:
    return f"fix plate_move plate move linear {float(v):.12g} 0.0 0.0 units box"
