"""``sepp-net plot RESULT.csv``: columns against time, grouped by unit."""
import pytest

from sepp_net.analysis.plots import guess_unit
from sepp_net.cli import main

from test_analysis_parts import MSD_YAML, TANK_YAML, write_yaml


def test_plot_a_result_csv(tmp_path, capsys):
    net = write_yaml(tmp_path, MSD_YAML)
    csv_path, fig = tmp_path / "out.csv", tmp_path / "fig.png"
    assert main(["simulate", str(net), "-o", str(csv_path)]) == 0
    assert main(["plot", str(csv_path), "--y", "x,v", "-o", str(fig)]) == 0
    assert fig.stat().st_size > 10_000
    assert main(["plot", str(csv_path), "-o", str(fig), "--netlist", str(net),
                 "--title", "msd"]) == 0
    capsys.readouterr()
    assert main(["plot", str(csv_path), "--y", "x,vv", "-o", str(fig)]) == 2
    assert "did you mean v" in capsys.readouterr().err
    assert main(["plot", str(tmp_path / "missing.csv"), "-o", str(fig)]) == 2


def test_pressure_columns_are_plotted_in_bar(tmp_path):
    net = write_yaml(tmp_path, TANK_YAML)
    csv_path, fig = tmp_path / "tank.csv", tmp_path / "tank.png"
    assert main(["simulate", str(net), "-o", str(csv_path)]) == 0
    assert main(["plot", str(csv_path), "-o", str(fig)]) == 0
    assert fig.stat().st_size > 10_000


@pytest.mark.parametrize("name, values, unit", [
    ("cylinder.A.p", [1e5], "Pa"), ("p", [0.5], "1"), ("x", [0.1], "m"),
    ("mass.v", [0.0], "m/s"), ("valve.A.m_flow", [1e-3], "kg/s"), ("tank.T", [293.0], "K"),
    ("shaft.phi", [1.0], "rad"), ("pA", [6e5], "1"), ("u", [1.0], "1"), ("foo", [1.0], "1")])
def test_units_guessed_from_the_domains_declarations(name, values, unit):
    """A column without a unit whose last part names a variable of a registered domain
    takes that variable's unit (pneumatic p, T, m_flow; translational x, v; rotational
    phi), unless its values stay below 1e-3 of the variable's nominal (p = 0.5 is not
    Pa); an alias (pA, u) or any other name is a pure number."""
    assert guess_unit(name, values) == unit
