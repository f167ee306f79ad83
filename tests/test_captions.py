"""The report's figure captions say what the figure shows under the config that drew it:
rendered as Snakemake renders them (Jinja with the job's `snakemake` namespace, then
docutils), for the default config and for an overlay that changes what they mention."""
import copy
from pathlib import Path
from types import SimpleNamespace

import pytest
from chuteflow.figures.registry import FIGURES
from chuteflow.lab import load_config
from docutils.core import publish_parts
from jinja2 import Environment

ROOT = Path(__file__).resolve().parent.parent
CAPTIONS = ROOT / "workflow" / "report" / "figures.rst"
DEFAULT = load_config(ROOT / "config" / "config.yaml")


def caption(name: str, cfg: dict) -> str:
    env = Environment(trim_blocks=True, lstrip_blocks=True)   # as snakemake.report's
    text = env.from_string(CAPTIONS.read_text()).render(
        snakemake=SimpleNamespace(wildcards=SimpleNamespace(name=name), config=cfg))
    return " ".join(text.split())


def with_(cfg: dict, **sections) -> dict:
    out = copy.deepcopy(cfg)
    for sec, keys in sections.items():
        out[sec] |= keys
    return out


@pytest.mark.parametrize("name", [f.name for f in FIGURES])
def test_every_figure_has_a_caption_that_docutils_renders_cleanly(name):
    text = caption(name, DEFAULT)
    assert len(text) > 200, name
    html = publish_parts(text, writer_name="html",
                         settings_overrides={"report_level": 2, "halt_level": 5})["body"]
    assert "system-message" not in html, name


def test_the_velocity_caption_names_the_fit_weighting_the_config_uses():
    assert DEFAULT["fit"]["weighting"] == "none"
    text = caption("fig05_velocity", DEFAULT)
    assert "same weight" in text and "fit.weighting: none" in text
    assert "floor" not in text
    for w, words in (("floored", "floor that makes χ²/dof = 1"), ("pooled", "pooled noise alone"),
                     ("window", "own scatter over the windows")):
        text = caption("fig05_velocity", with_(DEFAULT, fit={"weighting": w}))
        assert words in text and f"fit.weighting: {w}" in text and "same weight" not in text


def test_the_concentration_caption_follows_the_box_and_the_kernel():
    p = DEFAULT["profile"]
    text = caption("fig07_concentration", DEFAULT)
    assert f"box {p['box_width']} d wide" in text
    assert f"Gaussian (s.d. {p['kernel_width']} d)" in text
    text = caption("fig07_concentration",
                   with_(DEFAULT, profile={"box_width": 2.0, "kernel": "lucy",
                                           "kernel_width": 1.25}))
    assert "box 2.0 d wide" in text and "lucy kernel (half-width 1.25 d)" in text
    assert "Gaussian" not in text


def test_the_model_caption_names_the_calibration_width():
    w = DEFAULT["model"]["calibration_width"]
    assert f"fits 2b = {w} where it was fitted" in caption("fig11_model_widths", DEFAULT)
    other = with_(DEFAULT, model={"calibration_width": 28})
    assert "fits 2b = 28 where it was fitted" in caption("fig11_model_widths", other)


def test_the_ngf_caption_follows_where_its_parameters_come_from():
    assert DEFAULT["ngf"]["parameters"] == "measured"
    assert "nothing fitted to the chute" in caption("fig_ngf_compare", DEFAULT)
    fitted = caption("fig_ngf_compare", with_(DEFAULT, ngf={"parameters": "fit"}))
    assert "calibrated on the same single scene" in fitted
    assert "nothing fitted" not in fitted
