"""What a library registers in the core when it is loaded, and what the core then takes
from it instead of knowing it: domains (``register_domain``), units (``define_unit``),
display units (``display_as``, a domain variable's ``display``) and reports
(``register_report``); and the core's defaults that used to be the test stand's names
(``synthesize`` writes the netlist's outputs)."""
import numpy as np
import pytest

import sepp_net
from sepp_net.domains import Domain, Variable, register_domain, registered_domains
from sepp_net.reports import register_report, registered_reports, report
from sepp_net.units import define_unit, display_as, display_unit, to_si

from test_analysis_parts import MSD_YAML, write_yaml


def test_the_shipped_library_registers_its_domains_units_and_report():
    """Loading the library registers pneumatic, translational, rotational and thermal
    (signal is the core's own, first), the normal litre (1 NL = 1.185 g of air), the
    display units bar, mm, g/s, deg, l/min, and the report "air"."""
    names = [d.name for d in registered_domains()]
    assert names[0] == "signal"
    assert {"pneumatic", "translational", "rotational", "thermal"} <= set(names)
    assert to_si("1 NL", "kg") == pytest.approx(1.185e-3, rel=1e-15)
    assert [display_unit(u)[1] for u in ("Pa", "m", "kg/s", "rad", "m^3/s")] == \
        ["bar", "mm", "g/s", "deg", "l/min"]
    assert display_unit("m^3/s")[0] == 6e4 and display_unit("rad")[0] == \
        pytest.approx(180 / np.pi, rel=1e-14)
    assert "air" in registered_reports()


def test_a_domain_fills_a_missing_display_unit_but_does_not_replace_one():
    """A variable's ``display`` is taken where its unit has no display unit yet (here
    J/K, shown in kJ/K); a second domain showing Pa in psi does not change the bar the
    pneumatic domain chose: only an explicit display_as does."""
    register_domain(Domain("entropic", across=(Variable("S_e", "J/K", display="kJ/K"),),
                           through=(Variable("S_e_flow", "J/(K*s)"),)))
    assert display_unit("J/K") == (1e-3, "kJ/K")
    register_domain(Domain("psi_shown", across=(Variable("p_psi", "Pa", display="psi"),),
                           through=(Variable("q_psi", "m^3/s"),)))
    assert display_unit("Pa") == (1e-5, "bar")
    display_as("J/K", "J/K")
    assert display_unit("J/K") == (1.0, "J/K")


def test_a_unit_a_library_defines_is_read_everywhere():
    """define_unit adds a unit in pint's syntax (defining it again is harmless): a value
    written in it converts to SI."""
    define_unit("drop = 0.05 mL")
    define_unit("drop = 0.05 mL")
    assert to_si("20 drop", "m^3") == pytest.approx(1e-6, rel=1e-12)


def test_a_registered_report_is_made_from_a_result(tmp_path):
    """register_report("peak_x", f, applies=...) makes ``report(res, "peak_x")`` f(res)
    and lists it for the models it applies to (here only this test's, so that the other
    tests' --summary is not changed by it)."""
    from sepp_net.reports import reports_for
    register_report("peak_x", lambda res: float(np.max(res["x"])),
                    applies=lambda model: model.netlist.name == "registry_msd",
                    doc="peak of x")
    net = write_yaml(tmp_path, MSD_YAML.replace("name: msd_yaml", "name: registry_msd"))
    model = sepp_net.compile(sepp_net.load(net))
    assert "peak_x" not in reports_for(sepp_net.compile(sepp_net.load(
        write_yaml(tmp_path, MSD_YAML, name="other.yaml"))))
    res = model.simulate(t_end=1.0)
    assert "peak_x" in reports_for(model)
    assert report(res, "peak_x") == float(np.max(res["x"]))


def test_synthesize_writes_every_output_by_default(tmp_path):
    """Without ``signals`` the record has one column per netlist output (x, v of the
    mass-spring-damper), none kept noiseless; with zero noise it is the simulation."""
    from sepp_net.diagnosis.synth import synthesize
    net = write_yaml(tmp_path, MSD_YAML)
    csv = tmp_path / "rec.csv"
    synthesize(net, csv, seed=1, noise={"m": 0.0, "m/s": 0.0})
    rec = sepp_net.Result.from_csv(csv)
    assert rec.names == ["x", "v"]
    res = sepp_net.compile(sepp_net.load(net)).simulate()
    assert rec["x"] == pytest.approx(res["x"], rel=1e-8, abs=1e-12)
    synthesize(net, csv, seed=1)
    assert np.std(sepp_net.Result.from_csv(csv)["v"] - res["v"]) == pytest.approx(5e-3,
                                                                                 rel=0.1)
