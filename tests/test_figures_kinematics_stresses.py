"""Figs. 7, 8/14, 10, fluctuations and yield drawn from the widths campaign's committed
profiles: they draw, their errors are the profile stage's kind, and Fig. 7 marks the
claims table's wall layer."""
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from chuteflow.claims.paper import concentration_layer
from chuteflow.figures import common, kinematics
from chuteflow.figures import stage as figures
from conftest import ROOT

W = ROOT / "studies" / "widths"
PROFILES = [str(W / "profiles" / f"w{w}_t0_lid_free.nc") for w in (10, 16, 28, 44)]
CAL, PARAMS = PROFILES[1], str(W / "post" / "model" / "params.nc")
pytestmark = pytest.mark.skipif(not all(Path(p).exists() for p in PROFILES + [PARAMS]),
                                reason="the widths campaign's profiles are not present")

INPUTS = {"fig07_concentration": dict(profiles=PROFILES),
          "fig08_14_stress_theory": dict(profiles=[CAL], params=PARAMS),
          "fig10_stress_profiles": dict(profile=CAL),
          "fig_fluctuations": dict(profile=CAL, params=PARAMS),
          "fig_yield": dict(profiles=PROFILES[:2])}


@pytest.mark.parametrize("name", sorted(INPUTS))
def test_the_figure_draws(name, tmp_path):
    out = tmp_path / f"{name}.png"
    figures.make(name, INPUTS[name], [str(out)], {"dpi": 40})
    assert out.stat().st_size > 1000


def test_seed_mean_se_is_the_profile_stages_error():
    d = xr.open_dataset(CAL)
    mean, se = common.seed_mean_se(d["C_window"].values, common.window_seeds(d))
    np.testing.assert_allclose(mean, d["C"].values)
    np.testing.assert_allclose(se, d["C_se"].values, rtol=1e-9)


def test_fig7_marks_the_claims_tables_wall_layer():
    import matplotlib.pyplot as plt

    d = xr.open_dataset(PROFILES[-1])
    fig, ax = plt.subplots()
    kinematics._concentration_panel(ax, d, claimed=True)
    b, layer = float(d.attrs["half_width"]), concentration_layer(d)
    xs = {round(float(line.get_xdata()[0]), 6) for line in ax.lines
          if len(set(line.get_xdata())) == 1}
    assert round(b - layer, 6) in xs and round(-(b - layer), 6) in xs
    assert any("claims table" in t.get_text() for t in ax.texts)
    plt.close(fig)


def test_fig6_draws_every_series_beside_the_campaign(tmp_path, monkeypatch):
    # the committed Fig. 6: the campaign, the free column, the blocked point and LAMMPS'
    # lid and free columns; with that many series the legend moves off the axes
    lam = sorted(str(p) for p in (ROOT / "studies/lammps/fits").glob("w*.nc"))
    lam_full = sorted(str(p) for p in (ROOT / "studies/lammps/full_column/fits").glob("w*.nc"))
    full = sorted(str(p) for p in (ROOT / "studies/full_column/fits").glob("w*.nc"))
    beta = str(ROOT / "studies/margins/fits/beta_vs_width.nc")
    import matplotlib.pyplot as plt
    seen = {}
    real_save = kinematics.save

    def keep(fig, outputs, dpi):
        ax = fig.axes[0]
        seen["labels"] = ax.get_legend_handles_labels()[1]
        seen["outside"] = ax.get_legend().get_bbox_to_anchor().x0 > ax.bbox.x1 - 1
        real_save(fig, outputs, dpi)

    monkeypatch.setattr(kinematics, "save", keep)
    out = tmp_path / "fig06.png"
    figures.make("fig06_beta", {"beta": beta, "full": full, "lammps": lam,
                                "lammps_full": lam_full}, [str(out)], {"dpi": 40})
    plt.close("all")
    assert any("LAMMPS (soft contacts), lid scene" in lab for lab in seen["labels"])
    assert any("LAMMPS, free-surface column" in lab for lab in seen["labels"])
    assert seen["outside"] and out.stat().st_size > 1000
