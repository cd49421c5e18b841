"""A seeded, band-limited noise source (a deterministic function of time)."""
from __future__ import annotations

import math

import casadi as ca
import numpy as np

from sepp_net.component import Component, Output, Param


def noise_terms(seed: int, n: int):
    """Frequencies (as fractions of f_max) and phases [rad] of the ``n`` cosines: one
    frequency drawn uniformly in each band ((k-1)/n, k/n] (stratified, so no common
    period), one phase uniform in [0, 2π); numpy's PCG64 generator seeded with ``seed``."""
    rng = np.random.default_rng(seed)
    u = rng.random(n)
    phases = rng.random(n) * 2 * math.pi
    return (np.arange(n) + 1.0 - u) / n, phases


class BandLimitedNoise(Component, type_name="signal.BandLimitedNoise"):
    """Band-limited noise: ``y = offset + rms·sqrt(2/n)·Σ_k cos(2π f_k t + φ_k)``.

    Sum of n cosines (spectral representation, Shinozuka & Deodatis, "Simulation of
    stochastic processes by spectral representation", Appl. Mech. Rev. 44(4), 1991)
    with one random frequency f_k in each of n equal bands of [0, f_max] and random
    phases φ_k, both from ``seed``: the same seed gives the same signal in every run and
    on every machine. The spectrum is flat up to f_max (one-sided PSD ≈ rms²/f_max) and
    zero above; the mean square is rms² (each cosine contributes 1/2), the values are
    close to Gaussian for large n. A deterministic, smooth function of time: the
    integrator follows it with steps of about 1/(10 f_max). Source of the semantics:
    Modelica.Blocks.Noise.BandLimitedWhiteNoise (seeded, band limit a parameter).
    Reference test: no power above f_max, rms, reproducibility by seed.
    """
    rms = Param("*", default=1.0, min=0, rule="y", doc="root mean square of the noise")
    f_max = Param("Hz", default=10.0, min=0, min_open=True, doc="band limit")
    n = Param("1", default=64, structural=True, min=1, doc="number of cosines (frequency bands)")
    seed = Param("1", default=0, structural=True, min=0, doc="random seed (an integer)")
    offset = Param("*", default=0.0, rule="y", doc="mean value")
    y = Output("*", doc="noise")

    def equations(self):
        for key in ("n", "seed"):
            value = getattr(self, key)
            if not isinstance(value, int) or isinstance(value, bool):
                raise ValueError(f"{key} must be a whole number, got {value!r}")
        freqs, phases = noise_terms(self.seed, self.n)
        waves = sum(ca.cos(2 * math.pi * float(f) * self.f_max * self.time + float(p))
                    for f, p in zip(freqs, phases))
        self.eq(self.y, self.offset + self.rms * math.sqrt(2.0 / self.n) * waves)
