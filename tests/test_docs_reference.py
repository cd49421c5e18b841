"""The component reference is generated from the declarations and must not drift."""
from pathlib import Path

from sepp_net.docgen import component_reference

DOC = Path(__file__).parent.parent / "docs" / "components.md"


def test_component_reference_is_up_to_date():
    assert DOC.read_text() == component_reference(), (
        "docs/components.md is stale: run  python -m sepp_net.docgen docs/components.md")


def test_every_library_component_documents_its_parameters():
    text = component_reference()
    for name in ("pneumatic.Orifice", "pneumatic.Cylinder", "mechanical.Mass", "signal.PID"):
        assert f"### `{name}`" in text
    assert "| `area` | m^2 |" in text
