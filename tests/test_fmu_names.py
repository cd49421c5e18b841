"""FMU export of hostile names and text: modelDescription.xml stays well-formed, every
variable has a legal FMI structured name, and one input drives one parameter.

Checked: a description, a parameter doc and a netlist name with control characters,
``<``, ``&`` and quotes export to an XML that parses (XML 1.0 admits no control character
but tab, newline and return: they are written as their escapes), with the text otherwise
kept; input names ``1`` and ``''`` and two inputs bound to one parameter are refused at
their netlist line with exit 2 (before any C compiler runs).
"""
import xml.etree.ElementTree as ET
import zipfile

import pytest

from sepp_net.cli import main
from sepp_net.fmu.layout import _STRUCTURED
from sepp_net.jit import find_compiler

NET = """\
name: "odd \\x01 name <&>"
description: "a \\x07bell, a <tag> & \\"quotes\\" and a tab\\there"
parameters:
  k: {value: 2, doc: "gain \\x1b[31m red"}
components:
  src:  {type: signal.Constant, k: 1}
  gain: {type: signal.Gain, k: $k}
connections:
  - [src.y, gain.u]
INPUTS
outputs: {y: gain.y}
simulation: {t_end: 0.01 s, output_step: 1 ms}
"""


def _write(tmp_path, inputs=""):
    path = tmp_path / "odd.yaml"
    path.write_text(NET.replace("INPUTS\n", inputs))
    return path


@pytest.mark.skipif(find_compiler() is None, reason="no C compiler")
def test_control_characters_and_markup_give_a_well_formed_model_description(tmp_path):
    """The XML parses; '<tag> & "quotes"' survive as text, \\x07 as its escape."""
    fmu = tmp_path / "odd.fmu"
    assert main(["export", str(_write(tmp_path)), "-o", str(fmu)]) == 0
    with zipfile.ZipFile(fmu) as zf:
        root = ET.fromstring(zf.read("modelDescription.xml"))
    desc = root.get("description")
    assert '<tag> & "quotes"' in desc and "\\x07bell" in desc and "\t" in desc
    assert root.get("modelName") == "odd \\x01 name <&>"
    docs = {v.get("name"): v.get("description") for v in root.iter("ScalarVariable")}
    assert docs["k"] == "gain \\x1b[31m red"


@pytest.mark.parametrize("inputs, words", [
    ("inputs: {'1': src.k}\n", "input '1' is not a name"),
    ("inputs: {'': src.k}\n", "input '' is not a name"),
    ("inputs: {a: src.k, b: src.k}\n", "input 'b': 'src.k' is already the input 'a'"),
])
def test_illegal_or_doubled_inputs_are_refused_at_their_line(tmp_path, capsys, inputs,
                                                             words):
    """check and export: exit 2 with the netlist line of the input (line 10)."""
    path = _write(tmp_path, inputs)
    for argv in (["check", str(path)], ["export", str(path), "-o", str(tmp_path / "x.fmu")]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert f"{path}:10:" in err and words in err, err
    assert not (tmp_path / "x.fmu").exists()


@pytest.mark.parametrize("name, ok", [("cyl.A.p", True), ("der(cyl.x)", True), ("k", True),
                                      ("1", False), ("", False), ("a..b", False),
                                      ("der(x", False), ("a b", False), ("x)", False)])
def test_the_structured_name_rule(name, ok):
    """FMI 2.0 §2.2.9 structured names: identifiers joined by dots, or der(name)."""
    assert bool(_STRUCTURED.match(name)) is ok
