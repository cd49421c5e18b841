"""Units: quantities to SI, dimension errors."""
import pytest

from sepp_net.units import UnitError, si_unit, to_si


@pytest.mark.parametrize("text, unit, si", [
    ("7 bar", "Pa", 7e5), ("50 cm^3", "m^3", 50e-6), ("7 mm^2", "m^2", 7e-6),
    ("20 degC", "K", 293.15), ("80 Hz", "Hz", 80.0), ("100 mm", "m", 0.1), ("1 L", "m^3", 1e-3),
    ("50 W/(m^2*K)", "W/(m^2*K)", 50.0), ("1 atm", "Pa", 101325.0), ("10 V", "V", 10.0),
    ("1 ms", "s", 1e-3), ("75 N*s/m", "N*s/m", 75.0), ("8 barA", "Pa", 8e5), ("1e-7", "1", 1e-7),
    ("1/60 Hz", "Hz", 1 / 60), ("-2.5 V", "*", -2.5), ("3 bar", "*", 3e5),
])
def test_quantities_to_si(text, unit, si):
    assert to_si(text, unit) == pytest.approx(si, rel=1e-12)


def test_bare_number_is_si():
    assert to_si(0.5, "m") == 0.5
    assert to_si(3, "Pa") == 3.0


def test_wrong_dimension_is_an_error():
    with pytest.raises(UnitError, match="dimension"):
        to_si("7 m", "Pa")


@pytest.mark.parametrize("bad", ["seven bar", "7 blargs", "", True, [1, 2]])
def test_unparsable_quantities(bad):
    with pytest.raises(UnitError):
        to_si(bad, "Pa")


def test_si_unit_strings():
    assert si_unit("bar") == "kg / m / s ** 2"
    assert si_unit("1") == "1"


def test_one_table_of_display_units():
    """Plots and reports show SI values through one table: 6e5 Pa is 6 bar, 0.1 m is
    100 mm, a velocity stays in m/s, a pure number has no label, 5e-4 m^3/s is 30 l/min."""
    from sepp_net.units import display_unit
    f, label = display_unit("Pa")
    assert (6e5 * f, label) == (pytest.approx(6.0), "bar")
    assert display_unit("m") == (1e3, "mm")
    assert display_unit("m/s") == (1.0, "m/s")
    assert display_unit("1") == (1.0, "")
    assert display_unit("J") == (1.0, "J")
    f, label = display_unit("m^3/s")              # a valve's flow, as data sheets give it
    assert (5e-4 * f, label) == (pytest.approx(30.0), "l/min")


def test_dimension_of_a_quantity_string():
    from sepp_net.units import dimension_of, si_unit_of
    assert dimension_of(6.0) is None and dimension_of("6") is None
    assert si_unit_of(dimension_of("6 bar")) == "kg / m / s ** 2"
    assert dimension_of("5 V") == dimension_of("5 kg*m^2/(A*s^3)")
