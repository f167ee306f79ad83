"""The one list of figures: every entry has a drawing function, its inputs become the paths
the Snakefile asks for, and the Snakefile can read it without the plotting stack."""
import subprocess
import sys

from chuteflow.core.scene import Scene
from chuteflow.figures import registry as figure_registry
from chuteflow.figures import stage as figures


def test_every_registered_figure_has_its_drawing_function():
    for fig in figure_registry.FIGURES:
        assert callable(figures.drawing(fig.name)), fig.name


def test_selections_become_one_path_per_group_or_one_path():
    groups = {g: [Scene.parse(f"{g}_s1")] for g in
              ("w8_t0_lid_free", "w10_t0_lid_free", "w8_t45_lid_free", "w16_t0_lid_blocked")}
    sets = figure_registry.scene_sets(groups, tilt_width=8, snapshot_seed=1,
                                      calibration="w10_t0_lid_free")
    assert sets["vertical_free"] == ["w10_t0_lid_free", "w8_t0_lid_free"]
    assert sets["stress_examples"] == ["w10_t0_lid_free", "w8_t45_lid_free"]
    paths = figure_registry.resolve(figure_registry.BY_NAME["fig06_beta"].inputs, sets, "res")
    assert paths == {"beta": "res/fits/beta_vs_width.nc",
                     "blocked": ["res/fits/w16_t0_lid_blocked.nc"]}
    run = figure_registry.resolve(figure_registry.BY_NAME["fig09_force_network"].inputs, sets)
    assert run == {"run": "results/runs/w10_t0_lid_free_s1.nc"}


def test_the_registry_imports_without_matplotlib_or_pymunk():
    code = ("import sys; import chuteflow.figures.registry; "
            "print('matplotlib' in sys.modules or 'pymunk' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
