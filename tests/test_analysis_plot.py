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
    ("pA", [6e5], "Pa"), ("cylinder.A.p", [1e5], "Pa"), ("p", [0.5], "1"),
    ("x", [0.1], "m"), ("mass.v", [0.0], "m/s"), ("valve.A.m_flow", [1e-3], "kg/s"),
    ("u", [1.0], "V"), ("tank.T", [293.0], "K"), ("foo", [1.0], "1")])
def test_units_guessed_from_column_names(name, values, unit):
    assert guess_unit(name, values) == unit
