"""A user's own effect: a clogged orifice passes less air than its nominal area says.

Loaded by a netlist with ``imports: [tank_effects.py]`` (docs/diagnosis.md, "Adding your
own effects"); written exactly as the library writes its effects
(sepp_net/components/effects/).
"""
from sepp_net.diagnosis import Effect, EffectParam


class CloggedOrifice(Effect, id="custom.clogged_orifice", applies_to="pneumatic.Orifice",
                     hints=("slow_slope", "pressure_lag")):
    """A partly clogged orifice (dirt, ice, a half-closed hand valve): only a fraction of
    its nominal area is open, Orifice area x fraction. The volume behind it fills and
    empties more slowly; the end pressure is unchanged."""
    fraction = EffectParam("1", default=0.8, min=0.05, max=1.0, show="%", scale=0.1,
                           doc="fraction of the nominal area still open")

    def bind(self, placement, values, base):
        area = f"{placement.at}.area"
        return {area: base[area] * values["fraction"]}
