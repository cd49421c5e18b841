"""Effects of the sensors a netlist's ``measured:`` block names (sepp_net.diagnosis.measure).

They are placed at the sensor component of a reading (``measured: x: {sensor:
transducer.y, ...}`` -> ``transducer``), so they change what the data column is compared
with *and*, the controller being wired to the same output, what the loop sees:
``sensor.gain`` scales a ``signal.Gain`` transducer's ``k``; ``sensor.lag`` and
``sensor.dead_time`` insert a ``signal.FirstOrder`` / ``signal.TransportDelay`` in
the line that drives the sensor's input ``u``; ``sensor.quantisation`` rounds a
reading to the step its data lie on (and puts a ``signal.Quantizer`` before a loop
that reads the same sensor). (A position offset is ``sensor.offset``
at the ``mechanical.PositionSensor``, upstream of the transducer: it reaches the same
reading.) A closed loop hides a feedback-sensor gain error from the reading alone: the
loop drives the reading to the reference whatever the gain; it shows only through the
physics (pressures, forces, the command) -- see docs/diagnosis.md.
"""
from __future__ import annotations

from sepp_net.diagnosis import Effect, EffectParam, Placement, sensors
from sepp_net.diagnosis.measure import lattice_step, readings

GAIN = "signal.Gain"
BLOCKS = (GAIN, "signal.FirstOrder", "signal.TransportDelay", "signal.Sum")


def _with_input(net) -> list[str]:
    """The measured sensors whose input ``u`` is connected (a signal block)."""
    return [s for s in sensors(net) if net.connected(f"{s}.u")]


class SensorGain(Effect, id="sensor.gain", applies_to=GAIN, hints=("slow_slope",
                                                                    "position_shift")):
    """Gain error of a measuring transducer (a signal.Gain named in ``measured:``): it
    converts with k (1 + error) where the data were converted with the nominal k. The
    reading is scaled; in a closed loop the controller reads the same transducer, so the
    piston goes to target / (1 + error) and only the pressures and forces show it."""
    error = EffectParam("1", 0.02, -0.5, 0.5, "relative gain error", show="%", scale=0.02,
                        start=0.0, scan=(0.05,))

    def targets(self, net):
        return [s for s in sensors(net) if net.top_level.get(s) == GAIN]

    def bind(self, pl, v, base):
        return {f"{pl.at}.k": base[f"{pl.at}.k"] * (1.0 + v["error"])}

    def caveat(self, net, at):
        if not net.connected(f"{at}.y"):
            return None
        return (f"the loop reads {at} too: a gain error of it does not show in the "
                "reading (the loop drives the reading to the reference), only through "
                "the physics (pressures, forces, the command)")


class _SensorInsert(Effect):
    """Base of effects that put a block into the line driving ``sensor.u``."""
    structural = True
    ROLE = ""

    def targets(self, net):
        return _with_input(net)

    def block(self) -> tuple[str, dict]:
        """The type and values of the inserted block."""
        raise TypeError(f"{type(self).__name__} must define block()")

    def place(self, net, at):
        name = net.unique_name(f"{at}_{self.ROLE}")
        type_name, values = self.block()
        net.add(name, type_name, **values)
        net.reroute(f"{at}.u", f"{name}.u")
        net.connect(f"{name}.y", f"{at}.u")
        return Placement(self, at, {self.ROLE: name})


class SensorLag(_SensorInsert, id="sensor.lag", applies_to=BLOCKS,
                hints=("delay", "oscillation")):
    """A slow measuring chain (filter, transducer bandwidth): a first-order lag tau
    before the sensor (a signal.FirstOrder inserted before its input u). The reading
    trails fast motion; in a closed loop the loop overshoots more."""
    ROLE = "lag"
    tau = EffectParam("s", 0.01, 1e-4, 0.5, "time constant of the sensor lag", show="ms",
                      scale=0.01, scan=(0.003, 0.04))

    def block(self):
        return "signal.FirstOrder", {"k": 1, "tau": self.params["tau"].default}

    def bind(self, pl, v, base):
        return {f"{pl.names['lag']}.tau": v["tau"]}


class SensorDeadTime(_SensorInsert, id="sensor.dead_time", applies_to=BLOCKS,
                     hints=("delay",)):
    """Dead time of the measuring chain (bus or sampling delay): a transport delay T
    before the sensor (a signal.TransportDelay, Pade order 2). The reading lags the
    motion by T at every speed; a loop reading it becomes less damped."""
    ROLE = "delay"
    T = EffectParam("s", 0.005, 1e-4, 0.2, "dead time", show="ms", scale=0.005,
                    scan=(0.002, 0.02))

    def block(self):
        return "signal.TransportDelay", {"delay": self.params["T"].default, "order": 2}

    def bind(self, pl, v, base):
        return {f"{pl.names['delay']}.delay": v["T"]}


class SensorQuantisation(Effect, id="sensor.quantisation", applies_to="measured signal"):
    """Quantisation of a measured signal (an encoder's resolution, an ADC's step): the
    reading is rounded to the step, step·round(reading/step), as the converter does;
    where the controller reads the same sensor, a signal.Quantizer of that step (in the
    sensor's output unit) is put before the loop too. The step is not fitted: it is the
    lattice the measured values lie on (their greatest common spacing); data that are
    not on a lattice give no candidate. Shows as a staircase of the reading and a
    constant error at rest of up to half a step."""
    structural = True
    reading = True
    step = EffectParam("*", 1e-4, 0.0, 1e12, "quantisation step of the reading, in "
                       "its unit", fit=False)

    def targets(self, net):
        """Every measured column not quantised yet: the ``measured:`` entries and the
        netlist outputs (a plain output is read through an ideal sensor)."""
        reads = readings(net)
        cols = list(dict.fromkeys([*reads, *net.outputs]))
        return [c for c in cols if c not in reads or reads[c].step == 0]

    def estimate(self, net, at, measured):
        q = lattice_step(measured[at]) if at in measured else None
        return None if q is None else {"step": q}

    def place(self, net, at):
        reading = readings(net).get(at)
        if reading is None or not net.connected(reading.source):
            return Placement(self, at)
        name = net.unique_name(f"{reading.sensor}_quantizer")
        net.add(name, "signal.Quantizer", q=reading.gain * 1e-4)
        net.reroute(reading.source, f"{name}.y")        # the loop reads the quantizer
        net.connect(reading.source, f"{name}.u")
        return Placement(self, at, {"quantizer": name}, fixed={"gain": reading.gain})

    def bind(self, pl, v, base):
        if "quantizer" not in pl.names:
            return {}
        return {f"{pl.names['quantizer']}.q": v["step"] * v["gain"]}

    def measure(self, pl, v):
        return {pl.at: {"step": v["step"]}}
