"""The effects of the shipped library: what the diagnosis may add to a netlist of its
components (``sepp-net effects`` lists them; docs/diagnosis.md explains each).

Importing this package registers every effect, in the order the diagnosis queues ties:
the pneumatic ones (cylinder seals and volumes, valve, supply), the mechanical ones
(sensor, load), then ``nominal.recalibrate``, then the effects added with the
measurement model and for real test stands (:mod:`.sensor`, :mod:`.stand`). :mod:`.signal` tells ``diagnose --drive``
how to play a measured signal. The declaration API is :mod:`sepp_net.diagnosis.effect`.
"""
from . import pneumatic, mechanical, nominal, signal, sensor, stand  # noqa: F401
