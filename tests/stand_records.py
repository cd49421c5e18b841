"""Synthetic records of the test stand (netlists/test_stand.yaml) as its tests use them:
``synthesize`` with the columns the stand records (position, both chamber pressures, the
command, the reference) and the reference written without noise, as a controller
computes it. Any keyword given overrides these."""
from functools import partial

from sepp_net.diagnosis.synth import synthesize as _synthesize

STAND_SIGNALS = ("x", "pA", "pB", "u", "ref")

synthesize = partial(_synthesize, signals=STAND_SIGNALS, noiseless=("ref",))
