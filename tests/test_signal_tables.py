"""signal.CsvSource, signal.Lookup1D, signal.Lookup2D against numpy/scipy and hand values."""
import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

import sepp_net
from sepp_net.netlist import load_document

TS, YS = [0.5, 1.0, 2.0, 4.0], [0.0, 2.0, 1.0, 4.0]


def _values(net, times, names):
    """Signals at ``times`` (a model with no state: the outputs are evaluated on the grid)."""
    res = sepp_net.compile(net).simulate(t_grid=np.asarray(times, dtype=float))
    return [np.asarray(res[n]) for n in names]


def _csv_net(tmp_path, text="time,value\n# comment\n" + "".join(
        f"{t},{y}\n" for t, y in zip(TS, YS)), **params):
    (tmp_path / "data").mkdir(exist_ok=True)
    (tmp_path / "data" / "cmd.csv").write_text(text)
    comp = ", ".join(f"{k}: {v}" for k, v in params.items())
    (tmp_path / "src.yaml").write_text(
        "components:\n"
        f"  src: {{type: signal.CsvSource, file: data/cmd.csv{', ' + comp if comp else ''}}}\n"
        "connections: []\n")
    return sepp_net.load(tmp_path / "src.yaml")


def _breakpoints(net, t_end):
    model = sepp_net.compile(net)
    return model.breakpoints(model.param_vector(), t_end)


def test_csv_source_linear_hold_at_samples_and_between(tmp_path):
    """Linear: y = np.interp(t) (end values held); the file is found relative to the
    netlist's folder; scale and offset apply; breakpoints at the table's ends only."""
    times = np.array([0.0, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0])
    net = _csv_net(tmp_path, scale=2.0, offset=0.5)
    (y,) = _values(net, times, ["src.y"])
    assert np.allclose(y, 2.0 * np.interp(times, TS, YS) + 0.5, atol=1e-12)
    assert _breakpoints(net, 5.0) == [0.5, 4.0]


def test_csv_source_previous_jumps_are_breakpoints(tmp_path):
    """Previous (zero-order hold): y = y_i on [t_i, t_{i+1}); every t_i is a breakpoint,
    and a lag driven by it integrates the staircase exactly."""
    net = _csv_net(tmp_path, interpolation="previous")
    times = [0.0, 0.5, 0.99, 1.0, 1.5, 2.0, 3.99, 4.0, 6.0]
    (y,) = _values(net, times, ["src.y"])
    assert np.allclose(y, [0, 0, 0, 2, 2, 1, 1, 4, 4])
    assert _breakpoints(net, 5.0) == TS
    net.add("lag", "signal.FirstOrder", tau=1.0)
    net.connect("src.y", "lag.u")
    res = sepp_net.compile(net).simulate(t_grid=np.array([0.0, 1.0, 2.0]), rtol=1e-9,
                                         atol=1e-10)
    assert res["lag.y"][-1] == pytest.approx(2.0 * (1 - np.exp(-1.0)), abs=1e-7)


def test_csv_source_pchip_and_extrapolations(tmp_path):
    """PCHIP = scipy's PchipInterpolator inside; linear extrapolation continues the end
    segments; periodic repeats with period t_n - t_0 = 3.5 s (breakpoints at the wraps)."""
    times = np.array([0.6, 1.3, 2.7, 3.9])
    (y,) = _values(_csv_net(tmp_path, interpolation="pchip"), times, ["src.y"])
    assert np.allclose(y, PchipInterpolator(TS, YS)(times), atol=1e-12)
    (y,) = _values(_csv_net(tmp_path, extrapolation="linear"), [0.0, 5.0], ["src.y"])
    assert np.allclose(y, [0.0 - 4.0 * 0.5, 4.0 + 1.5 * 1.0])
    net = _csv_net(tmp_path, extrapolation="periodic")
    (y,) = _values(net, [0.25, 4.5, 5.0, 7.0], ["src.y"])
    assert np.allclose(y, np.interp([3.75, 1.0, 1.5, 3.5], TS, YS))
    assert _breakpoints(net, 8.0) == [0.5, 4.0, 7.5]


def test_csv_source_semicolons_and_a_column(tmp_path):
    """';'-separated, values in the third column (column: 2)."""
    net = _csv_net(tmp_path, "t;a;b\n0;1;10\n1;2;30\n", column=2)
    (y,) = _values(net, [0.0, 0.5, 1.0], ["src.y"])
    assert np.allclose(y, [10, 20, 30])


def test_csv_source_bad_files_are_netlist_errors(tmp_path):
    """A missing file, decreasing times, a missing column: NetlistError with the line."""
    (tmp_path / "src.yaml").write_text(
        "components:\n  src: {type: signal.CsvSource, file: nowhere.csv}\nconnections: []\n")
    with pytest.raises(sepp_net.NetlistError, match=r"src.yaml:2.*nowhere.csv' not found"):
        sepp_net.load(tmp_path / "src.yaml")
    with pytest.raises(sepp_net.NetlistError, match="strictly increasing: point 3"):
        sepp_net.compile(_csv_net(tmp_path, "0,1\n2,3\n1,4\n"))
    with pytest.raises(sepp_net.NetlistError, match="no column 3"):
        sepp_net.compile(_csv_net(tmp_path, "0,1\n2,3\n", column=3))


def test_lookup_1d_nodes_between_and_extrapolation():
    """Linear: the nodes, midpoints = mean of neighbours, held / linearly continued ends;
    PCHIP = scipy's PchipInterpolator (monotone: no overshoot of a step-like table)."""
    net = sepp_net.Netlist(name="lut")
    net.add("src", "signal.Ramp", height=6.0, duration=6.0, offset=-1.0)   # u = t - 1
    net.add("lin", "signal.Lookup1D", x=TS, values=YS)
    net.add("ext", "signal.Lookup1D", x=TS, values=YS, extrapolation="linear")
    net.add("cub", "signal.Lookup1D", x=[0, 1, 2, 3], values=[0, 0, 1, 1], method="pchip")
    net.connect("src.y", "lin.u", "ext.u", "cub.u")
    times = np.array([0.0, 1.5, 1.75, 2.0, 3.0, 5.0, 6.0])
    u = times - 1.0
    lin, ext, cub = _values(net, times, ["lin.y", "ext.y", "cub.y"])
    assert np.allclose(lin, np.interp(u, TS, YS), atol=1e-12)
    assert lin[2] == pytest.approx(1.0)                                   # (0 + 2)/2
    assert np.allclose(ext[[0, -1]], [0.0 - 4.0 * 1.5, 4.0 + 1.5 * 1.0])
    ref = PchipInterpolator([0, 1, 2, 3], [0, 0, 1, 1])(np.clip(u, 0, 3))
    assert np.allclose(cub, ref, atol=1e-12) and cub.max() <= 1.0
    with pytest.raises(sepp_net.NetlistError, match="strictly increasing"):
        bad = sepp_net.Netlist(name="bad")
        bad.add("c", "signal.Constant")
        bad.add("lut", "signal.Lookup1D", x=[0, 1, 1], values=[0, 1, 2])
        bad.connect("c.y", "lut.u")
        sepp_net.compile(bad)


def test_lookup_2d_nodes_cell_centres_and_a_bilinear_function():
    """f = 1 + 2 u1 - u2 + 0.5 u1 u2 tabulated is reproduced exactly (bilinear); a node
    value; inputs clamped to the grid outside."""
    x1, x2 = [0.0, 1.0, 3.0], [-1.0, 0.0, 2.0, 5.0]
    f = lambda a, b: 1 + 2 * a - b + 0.5 * a * b  # noqa: E731
    table = [[f(a, b) for b in x2] for a in x1]
    net = sepp_net.Netlist(name="lut2")
    net.add("s1", "signal.Ramp", height=4.0, duration=4.0, offset=-0.5)   # u1 = t - 0.5
    net.add("s2", "signal.Ramp", height=-8.0, duration=4.0, offset=6.0)   # u2 = 6 - 2t
    net.add("lut", "signal.Lookup2D", x1=x1, x2=x2, values=table)
    net.connect("s1.y", "lut.u1")
    net.connect("s2.y", "lut.u2")
    times = np.array([0.0, 0.5, 1.5, 2.25, 3.0, 3.5, 4.0])
    (y,) = _values(net, times, ["lut.y"])
    u1 = np.clip(times - 0.5, 0.0, 3.0)
    u2 = np.clip(6.0 - 2 * times, -1.0, 5.0)
    assert np.allclose(y, f(u1, u2), atol=1e-12)
    assert y[5] == pytest.approx(table[2][0], abs=1e-12)                  # node (3, -1)
    with pytest.raises(sepp_net.NetlistError, match="3 rows"):
        net.components["lut"].values["values"] = table[:2]
        sepp_net.compile(net)


def test_csv_source_in_a_generated_document_and_a_subsystem(tmp_path):
    """load_document(doc, base_dir) and a subsystem file both resolve the CSV against
    their own folder: y(0.75) = (0 + 2)/2 = 1."""
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / "cmd.csv").write_text("".join(f"{t},{y}\n" for t, y in zip(TS, YS)))
    doc = {"components": {"src": {"type": "signal.CsvSource", "file": "cmd.csv"}},
           "connections": []}
    net = load_document(doc, tmp_path / "parts", name="generated")
    assert _values(net, [0.75], ["src.y"])[0][0] == pytest.approx(1.0)
    (tmp_path / "parts" / "cmd_source.yaml").write_text(
        "components:\n  src: {type: signal.CsvSource, file: cmd.csv}\nconnections: []\n")
    (tmp_path / "top.yaml").write_text(
        "components:\n  cmd: {type: subsystem, file: parts/cmd_source.yaml}\nconnections: []\n")
    net = sepp_net.load(tmp_path / "top.yaml")
    assert _values(net, [0.75], ["cmd.src.y"])[0][0] == pytest.approx(1.0)
