"""The default plot of `sepp-net simulate --plot` reads what the netlist declares."""
from pathlib import Path

import sepp_net

from test_analysis_parts import tank


def test_default_plot_reads_the_declared_outputs():
    """closed_loop.yaml declares x [m], v [m/s], pA, pB [Pa], u, ref [1]: the default plot
    takes them in order, one panel per unit (four here, the maximum); a
    netlist without aliases falls back to its recorded variables."""
    from sepp_net.plot import default_plot_names
    root = Path(__file__).resolve().parents[1]
    res = sepp_net.compile(sepp_net.load(root / "netlists" / "closed_loop.yaml")).simulate(
        t_end=0.05)
    names = default_plot_names(res)
    units = list(dict.fromkeys(res.unit(n) for n in names))
    assert names[:4] == ["x", "v", "pA", "pB"] and len(units) == 4
    assert all(n in res.aliases for n in names)
    model = sepp_net.compile(tank())
    res = model.simulate(t_end=0.1)
    res.aliases.clear()
    assert default_plot_names(res) == res.recorded[:len(default_plot_names(res))]

