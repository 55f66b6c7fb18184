"""Figures: PNGs of the expected size, and the panels, lines and bars the data calls for."""

from __future__ import annotations

import argparse

import numpy as np
import pytest
from PIL import Image

from fuzzyrl import load_rulebase, rulebase_path
from fuzzyrl.fuzzy.compiled import CompiledFIS
from fuzzyrl.plot import (
    DPI,
    PANEL_HEIGHT,
    PANEL_WIDTH,
    plot_arguments,
    plot_command,
    plot_rule_activity,
    plot_surface,
    plot_variables,
    surface_grid,
)


def _png_size(path) -> tuple[int, int]:
    with Image.open(path) as im:
        assert im.format == "PNG"
        return im.size


def test_plot_variables_draws_a_panel_a_variable_and_a_line_a_term(tmp_path):
    rb = load_rulebase(rulebase_path("cartpole_garic"))  # 4 inputs + 1 output: 2 rows of 3
    out = tmp_path / "vars.png"
    fig = plot_variables(rb, out)
    variables = (*rb.inputs, *rb.outputs)
    assert len(fig.axes) == len(variables)
    for ax, var in zip(fig.axes, variables, strict=True):
        assert ax.get_title() == var.name
        assert len(ax.lines) == len(var.terms)
        assert ax.get_xlim() == pytest.approx(var.range)
    # the first term of theta, NE1 = triangle -0.21 -0.21 0, starts at 1 on the range's left end
    first = fig.axes[0].lines[0]
    assert first.get_ydata()[0] == pytest.approx(1.0)
    assert _png_size(out) == (int(3 * PANEL_WIDTH * DPI), int(2 * PANEL_HEIGHT * DPI))


def test_plot_variables_draws_tsk_constants_as_vertical_lines(tmp_path):
    rb = load_rulebase(rulebase_path("power_control_actor"))
    fig = plot_variables(rb, tmp_path / "tsk.png")
    power = fig.axes[-1]
    constants = [t for t in rb.outputs[0].terms if t.shape == "constant"]
    xs = sorted(line.get_xdata()[0] for line in power.lines)
    assert xs == sorted(t.params[0] for t in constants)


def test_plot_surface_is_the_engine_on_a_grid(tmp_path):
    fis = CompiledFIS(load_rulebase(rulebase_path("tipping")))
    out = tmp_path / "surface.png"
    fig = plot_surface(fis, out, points=21)
    assert len(fig.axes) == 2  # the 3-D surface and its colour bar
    assert fig.axes[0].name == "3d"
    assert len(fig.axes[0].collections) == 1
    U, V, Z = surface_grid(fis, points=21)
    assert Z.shape == (21, 21)
    assert Z[3, 17] == pytest.approx(fis([U[3, 17], V[3, 17]])[0])
    lo, hi = fig.axes[1].get_ylim()  # the colour bar spans the surface's (facet-mean) values
    assert Z.min() <= lo < hi <= Z.max() and hi - lo > 0.8 * (Z.max() - Z.min())
    assert _png_size(out) == (600, 480)


def test_plot_surface_needs_two_inputs():
    rb = load_rulebase(rulebase_path("tipping"))
    one = rb.replace(inputs=rb.inputs[1:], rules=rb.rules[1:2])  # service and the rule on it
    with pytest.raises(ValueError, match="needs two inputs"):
        surface_grid(CompiledFIS(one))
    with pytest.raises(ValueError, match="two different indices"):
        surface_grid(CompiledFIS(rb), inputs=(0, 0))


def test_rule_activity_has_a_bar_a_rule_at_its_strength(tmp_path):
    fis = CompiledFIS(load_rulebase(rulebase_path("tipping")))
    x = [6.5, 9.8]
    out = tmp_path / "activity.png"
    fig = plot_rule_activity(fis, x, out)
    assert len(fig.axes) == 1 + fis.n_outputs
    bars = fig.axes[0].patches
    np.testing.assert_allclose([b.get_height() for b in bars], fis.strengths(x))
    tip = fig.axes[1]
    crisp = [line for line in tip.lines if line.get_linestyle() == "--"]
    assert len(crisp) == 1 and crisp[0].get_xdata()[0] == pytest.approx(fis(x)[0])
    fired = int((fis.strengths(x) > 0).sum())
    assert len(tip.lines) == fired + 1  # one implicated set a firing rule, and the output
    assert _png_size(out) == (int(2 * PANEL_WIDTH * DPI), int(1.3 * PANEL_HEIGHT * DPI))


def test_rule_activity_of_a_tsk_output_stems_the_rule_values(tmp_path):
    fis = CompiledFIS(load_rulebase(rulebase_path("cartpole_garic")))
    x = [0.03, 0.2, 0.5, -0.4]
    fig = plot_rule_activity(fis, x, tmp_path / "garic.png")
    stems = fig.axes[1].containers
    assert len(stems) == 1
    heights = stems[0].markerline.get_ydata()
    w = fis.strengths(x)
    np.testing.assert_allclose(sorted(heights), sorted(w[w > 0]))


def _args(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    plot_arguments(parser)
    return parser.parse_args(argv)


@pytest.mark.parametrize(
    ("extra", "size"),
    [
        ((), (int(3 * PANEL_WIDTH * DPI), int(PANEL_HEIGHT * DPI))),
        (("--input", "6.5,9.8"), (int(2 * PANEL_WIDTH * DPI), int(1.3 * PANEL_HEIGHT * DPI))),
        (("--kind", "surface"), (600, 480)),
    ],
    ids=["variables", "activity", "surface"],
)
def test_plot_command_writes_the_png(tmp_path, capsys, extra, size):
    out = tmp_path / "cli.png"
    status = plot_command(_args(rulebase_path("tipping"), "--out", str(out), *extra))
    assert status == 0
    assert _png_size(out) == size
    assert str(out) in capsys.readouterr().out


@pytest.mark.parametrize("bad", [("--input", "6.5"), ("--input", "6.5,x"), ("--kind", "activity")])
def test_plot_command_rejects_a_bad_input(tmp_path, capsys, bad):
    out = tmp_path / "never.png"
    assert plot_command(_args(rulebase_path("tipping"), "--out", str(out), *bad)) == 2
    assert not out.exists()
    assert "--input" in capsys.readouterr().out
