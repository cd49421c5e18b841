"""The node rule (sepp_net/nodes.py): a node without storage joined only by restrictions
gets the port volumes its components declare, stated by ``check``; ``nodes: {algebraic:
...}`` keeps it algebraic with a warning; a rigid Volume at another storage's port merges
into it, volumes added."""
from pathlib import Path

import pytest
import yaml

import sepp_net
from sepp_net.cli import main
from sepp_net.errors import NetlistError

CIRCUITS = Path(__file__).resolve().parent / "circuits"
TWO = CIRCUITS / "two_quick_exhaust_copies.yaml"


def doc(name: str) -> dict:
    return yaml.safe_load((CIRCUITS / name).read_text())


def test_check_states_the_port_volume_of_each_node(capsys):
    """One line per node: the node, '2 cm³' (two ports of 1 cm³), the ports and their
    capacity parameters, the component added."""
    assert main(["check", str(TWO)]) == 0
    out = capsys.readouterr().out
    assert ("node qe_1.P–valve_1.A: no storage; a 2 cm³ port volume is added as "
            "'node_qe_1_P' (pneumatic.Volume; ports: qe_1.P V_port, valve_1.A V_port)") in out


def test_the_volume_is_the_sum_of_the_ports_capacities_and_follows_netlist_parameters():
    """V_port written as $v on one port: the node volume is $v + 1 cm³, and a run with
    another v changes it without recompiling."""
    d = doc("two_quick_exhaust_copies.yaml")
    d["parameters"] = {"v": "3 cm^3"}
    d["components"]["qe_1"]["V_port"] = "$v"
    model = sepp_net.compile(sepp_net.load_document(d, CIRCUITS, "net"))
    assert model.parameters["node_qe_1_P.V"] == pytest.approx(4e-6)
    assert model.parameter_values(params={"v": 5e-6})["node_qe_1_P.V"] == pytest.approx(6e-6)


def test_the_users_netlist_is_not_edited():
    """compile() works on a copy: the loaded netlist keeps its components and connections;
    the model's netlist has the node storage."""
    net = sepp_net.load(TWO)
    names, conns = list(net.components), len(net.connections)
    model = sepp_net.compile(net)
    assert list(net.components) == names and len(net.connections) == conns
    assert "node_qe_1_P" in model.netlist.components
    assert "node_qe_1_P.p" not in model.recorded()          # not a new CSV column
    assert "node_qe_1_P.p" in model.names                   # but readable by name


def test_algebraic_by_choice_warns_that_flows_can_vanish(capsys, tmp_path):
    """nodes: {algebraic: [valve_1.A]}: no volume added; check warns at the node."""
    d = doc("two_quick_exhaust_copies.yaml")
    d["nodes"] = {"algebraic": ["valve_1.A"]}
    path = tmp_path / "net.yaml"
    path.write_text(yaml.safe_dump(d, sort_keys=False))
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    assert "node qe_1.P–valve_1.A: no storage, kept algebraic (nodes: algebraic)" in out
    assert "can vanish together" in out and "[warning]" in out
    assert "port volume is added" not in out


def test_algebraic_names_a_node_that_has_a_storage(tmp_path):
    """Naming a port whose node has a storage is a netlist error at the nodes: line."""
    d = doc("two_quick_exhaust_copies.yaml")
    d["nodes"] = {"algebraic": ["cyl_2.A"]}
    with pytest.raises(NetlistError) as err:
        sepp_net.compile(sepp_net.load_document(d, CIRCUITS, "net"))
    assert "cyl_2.A" in str(err.value) and "has a storage" in str(err.value)


@pytest.mark.parametrize("value, message", [("some", "must be 'all' or a list"),
                                            (["nope.A"], "unknown component 'nope'")])
def test_bad_nodes_settings_are_netlist_errors(value, message):
    d = doc("two_quick_exhaust_copies.yaml")
    d["nodes"] = {"algebraic": value}
    with pytest.raises(NetlistError, match=message):
        sepp_net.load_document(d, CIRCUITS, "net")


def test_a_volume_at_a_cylinder_port_merges_and_its_names_follow(capsys):
    """tank (50 cm³) at cyl.A: one storage, cyl.V0 = 60 cm³; the output p_tank (tank.p)
    reads cyl.A.p; check states the merge."""
    path = CIRCUITS / "volume_at_cylinder_port.yaml"
    model = sepp_net.compile(sepp_net.load(path))
    assert "tank" not in model.netlist.components
    assert model.parameters["cyl.V0"] == pytest.approx(60e-6)
    assert model.dae.aliases["p_tank"] == "cyl.A.p"
    assert main(["check", str(path)]) == 0
    assert ("tank (pneumatic.Volume) merged into cyl.A: one well-mixed volume, cyl.V0 = "
            "10 cm³ + 50 cm³") in capsys.readouterr().out


def test_two_chambers_in_one_node_stay_an_error():
    """Two cylinder chambers joined directly cannot merge (neither is a rigid volume)."""
    d = doc("two_identical_copies.yaml")
    d["connections"].append(["cyl_1.A", "cyl_2.A"])
    with pytest.raises(NetlistError, match="two storages in one connection set"):
        sepp_net.compile(sepp_net.load_document(d, CIRCUITS, "net"))


def test_zero_port_volumes_leave_the_node_algebraic(capsys, tmp_path):
    """V_port: 0 on every port of the node: nothing to add; check warns."""
    d = doc("valves_in_series.yaml")
    d["components"]["v1"]["V_port"] = 0
    d["components"]["v2"]["V_port"] = 0
    path = tmp_path / "net.yaml"
    path.write_text(yaml.safe_dump(d, sort_keys=False))
    assert main(["check", str(path)]) == 0
    assert "its port volumes are 0" in capsys.readouterr().out


def test_the_node_rule_leaves_the_users_netlist_as_loaded():
    """compile() adds node volumes to a copy: the loaded netlist keeps its text and
    components, writes unchanged, and a Model still stands for its file (diagnose)."""
    from sepp_net.diagnosis.inputs import netlist_file
    path = Path(__file__).resolve().parent.parent / "netlists" / "reciprocating_cylinder.yaml"
    net = sepp_net.load(path)
    before = (dict(net.top_level), list(net.components), net.to_yaml())
    model = sepp_net.compile(net)
    assert any(n.startswith("node_") for n in model.netlist.components)
    assert (dict(net.top_level), list(net.components), net.to_yaml()) == before
    assert netlist_file(model) == path
