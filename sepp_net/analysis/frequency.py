"""Frequency response from a parameter input to an output, two ways.

:func:`bode_linear`: the DAE linearised at the operating point (:func:`linearize`),
``G(j2πf) = C (j2πf I − A)⁻¹ B + D``. Small-signal, exact, fast.

:func:`bode_sweep`: one simulation per frequency with a sine on the input, and the first
harmonic of the output over whole periods after settling (large-signal Bode: gain and
phase depend on the amplitude, as the thesis's §5.4 cutoff does). The sine comes from
the netlist when the input is the offset of a source that declares a
:class:`~sepp_net.excitation.Harmonic` (or a netlist parameter that sets it): that
source's frequency is set per point, and its amplitude too if ``amplitude`` is given.
Otherwise the sine is added to the input parameter itself,
``θ(t) = θ0 + amplitude · sin(2πft)``, by substitution in the compiled DAE. Each run
starts from the steady state at the offset (amplitude 0); the gain is the ratio of the
output's first harmonic to the sine's, both taken on the same samples.

Gains are in dB of (output unit)/(input unit); ``BodeResult.cutoff()`` is the frequency
where the gain has dropped ``drop`` dB (3) below the DC gain of the linearisation
(bode_linear) or below the gain at the lowest frequency of the sweep (bode_sweep).
:func:`log_frequencies` gives a log-spaced grid of frequencies.
"""
from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import NetlistError, SolverError
from ..excitation import Harmonic, declared
from ..result import pandas, write_atomic
from ..simulate import Model
from ._common import InjectedModel, SineWave, output_name, param_value, sensitivity
from .linear import linearize
from .parallel import run_tasks
from .static import commanded
from .steady import steady_state


@dataclass
class BodeResult:
    """Frequency response ``response`` (complex) at ``f_Hz`` from ``input`` to ``output``."""
    f_Hz: np.ndarray
    response: np.ndarray
    input: str
    output: str
    method: str
    units: tuple[str, str] = ("1", "1")
    meta: dict = field(default_factory=dict)

    @property
    def gain_dB(self) -> np.ndarray:
        with np.errstate(divide="ignore"):
            return 20.0 * np.log10(np.abs(self.response))

    @property
    def phase_deg(self) -> np.ndarray:
        """Phase in degrees, unwrapped along frequency, the first point in (−180, 180]."""
        ok = np.isfinite(self.response)
        out = np.full(len(self.response), np.nan)
        if ok.any():
            ph = np.unwrap(np.angle(self.response[ok]))
            ph -= 2 * np.pi * np.ceil((ph[0] - np.pi) / (2 * np.pi))
            out[ok] = np.degrees(ph)
        return out

    @property
    def reference_dB(self) -> float:
        """The gain the cutoff is measured from: the linearisation's DC gain (linear
        method), else the gain at the lowest frequency."""
        dc = self.meta.get("dc_gain")
        if dc is not None and np.isfinite(dc) and dc != 0 and abs(dc) < 1e12:
            return float(20 * np.log10(abs(dc)))
        g = self.gain_dB
        ok = np.isfinite(g)
        return float(g[ok][0]) if ok.any() else math.nan

    def cutoff(self, drop: float = 3.0) -> float:
        """First frequency where the gain is ``drop`` dB below :attr:`reference_dB`
        (log-linear interpolation); NaN if it never drops that far."""
        g = self.gain_dB
        ok = np.isfinite(g)
        f, g = self.f_Hz[ok], g[ok]
        if len(g) < 1:
            return math.nan
        level = self.reference_dB - drop
        below = np.nonzero(g <= level)[0]
        if not len(below):
            return math.nan
        k = int(below[0])
        if k == 0:
            return float(f[0]) if len(g) == 1 or g[0] == level else math.nan
        lf0, lf1 = np.log10(f[k - 1]), np.log10(f[k])
        frac = (g[k - 1] - level) / (g[k - 1] - g[k])
        return float(10 ** (lf0 + frac * (lf1 - lf0)))

    def to_csv(self, path: str | Path | None = None) -> str:
        """``f_Hz,gain_dB,phase_deg``, written atomically if ``path``."""
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(["f_Hz", "gain_dB", "phase_deg"])
        for row in zip(self.f_Hz, self.gain_dB, self.phase_deg):
            w.writerow([f"{v:.10g}" for v in row])
        text = buf.getvalue()
        if path is not None:
            write_atomic(path, text)
        return text

    def to_dataframe(self):
        """The columns of :meth:`to_csv` (gain_dB, phase_deg) indexed by f_Hz; needs the
        ``pandas`` extra."""
        pd = pandas()
        return pd.DataFrame({"gain_dB": self.gain_dB, "phase_deg": self.phase_deg},
                            index=pd.Index(self.f_Hz, name="f_Hz"))

    def plot(self, path=None, *, title: str = "", others=()):
        """Gain and phase against log frequency; ``others``: more BodeResults to overlay."""
        from .plots import plot_bode
        return plot_bode([self, *others], path, title)


def log_frequencies(f_min: float, f_max: float, points: int) -> np.ndarray:
    if not (0 < f_min < f_max) or points < 1:
        raise ValueError(f"need 0 < f_min < f_max and points >= 1 (got {f_min}, {f_max}, "
                         f"{points})")
    return np.logspace(math.log10(f_min), math.log10(f_max), int(points))


def find_sine_source(model: Model, name: str, *, params: dict | None = None):
    """``(component, d offset/d input, output variable)`` of the sine source (a
    component declaring a :class:`~sepp_net.excitation.Harmonic`) whose offset the input
    ``name`` sets, or None."""
    comps = model.netlist.components
    sines = {c: h for c in comps if (h := wave_of(model, c)) is not None}
    if not sines:
        return None
    if "." in name and name.rsplit(".", 1)[0] in comps and name in model.param_names:
        comp, pname = name.rsplit(".", 1)
        if comp in sines and pname == sines[comp].offset:
            return comp, 1.0, _first_output(model, comp)
        return None
    _, s = sensitivity(model, name, params=params)
    found = []
    for c, h in sines.items():
        ds = s[model.param_names.index(f"{c}.{h.offset}")]
        if ds != 0.0:
            found.append((c, float(ds), _first_output(model, c)))
    if len(found) > 1:
        raise NetlistError(f"parameter '{name}' sets the offset of several sine sources "
                           f"({', '.join(f[0] for f in found)})",
                           file=model.netlist.file, hint="name one source's offset, e.g. "
                           f"--input {found[0][0]}.{sines[found[0][0]].offset}")
    return found[0] if found else None


def wave_of(model: Model, comp: str) -> Harmonic | None:
    """The :class:`~sepp_net.excitation.Harmonic` component ``comp`` declares, or None."""
    return declared(model.netlist.components[comp].cls, Harmonic)


def _first_output(model, comp):
    outs = list(model.netlist.components[comp].cls.of_kind("output"))
    return f"{comp}.{outs[0]}"


def ideal_gain(model: Model, ideal, input: str, *, params: dict | None = None) -> float:
    """d(ideal output)/d(input) at the input's value: the gain the input commands
    (``"$ref_offset / 25"`` -> 0.04 m/V), by a central difference (exact for a line)."""
    u0 = param_value(model, input, params=params)
    du = 1e-3 * max(abs(u0), 1.0)
    lo, hi = commanded(model, ideal, input, [u0 - du, u0 + du], params=params)
    return float((hi - lo) / (2 * du))


def bode_linear(model: Model, input: str, output: str, f_Hz, *, params: dict | None = None,
                t: float | None = None, op=None, ideal=None) -> BodeResult:
    """Small-signal frequency response from the linearisation (module docstring). A sine
    source driven by ``input`` is set to amplitude 0 for the operating point. ``ideal``:
    the output the input commands (``"$ref_offset / 25"``), to which the figure
    normalises the gain (:func:`ideal_gain`)."""
    params = dict(params or {})
    src = find_sine_source(model, input, params=params)
    if src is not None:
        params[f"{src[0]}.{wave_of(model, src[0]).amplitude}"] = 0.0
    lin = linearize(model, input, output, params=params, op=op, t=t)
    f = np.asarray(f_Hz, dtype=float)
    G = lin.frequency_response(f)
    return BodeResult(f, G, input, output, "linear",
                      (model.unit(input), model.unit(output)),
                      {"eigenvalues": lin.eigenvalues, "op_method": lin.op.method,
                       "dc_gain": lin.dc_gain(), "model": model.netlist.name,
                       **_ideal_meta(model, ideal, input, params)})


def _ideal_meta(model, ideal, input, params) -> dict:
    """``{"ideal": how, "ideal_gain": gain}`` for a BodeResult's meta, or {} without one."""
    if ideal is None:
        return {}
    return {"ideal": getattr(ideal, "__name__", str(ideal)),
            "ideal_gain": ideal_gain(model, ideal, input, params=params)}


class _SinePoint:
    """One frequency of a sine sweep (picklable; the injected model is rebuilt once per
    worker process when needed)."""

    def __init__(self, input, output, base, src, amplitude, x0, settle_periods,
                 measure_periods, ppp, t_start, sim, inject_s, src_output=None, wave=None):
        self.input, self.output, self.base, self.src = input, output, base, src
        self.amplitude, self.x0 = amplitude, x0
        self.settle_periods, self.measure_periods, self.ppp = (settle_periods,
                                                               measure_periods, ppp)
        self.t_start, self.sim, self.inject_s = t_start, sim, inject_s
        self.src_output, self.wave = src_output, wave
        self._injected = None

    def _model(self, model):
        if self.inject_s is None or isinstance(model, InjectedModel):
            return model
        if self._injected is None:
            self._injected = InjectedModel(model, self.input, self.inject_s, SineWave())
        return self._injected

    def __call__(self, model, item):
        f, t_settle = item                  # frequency [Hz], settling time [s]
        model = self._model(model)
        n_settle = max(self.settle_periods, int(math.ceil(t_settle * f - 1e-9)))
        n_total = n_settle + self.measure_periods
        ppp = self.ppp
        t0 = self.t_start
        grid = np.concatenate([[0.0] if t0 > 0 else [],
                               t0 + np.arange(n_total * ppp + 1) / (f * ppp)])
        params = dict(self.base)
        if self.src is not None:
            params[f"{self.src}.{self.wave.freq}"] = f
            if self.amplitude is not None:
                params[f"{self.src}.{self.wave.amplitude}"] = self.amplitude
        else:
            params.update({"~amp": self.amplitude, "~freq": f})
        try:
            res = model.simulate(t_grid=grid, params=params, x0=self.x0,
                                 max_step=1.0 / (20.0 * f), **self.sim)
        except (SolverError, NetlistError, RuntimeError) as exc:
            return complex(np.nan, np.nan), f"{type(exc).__name__}: {exc}"
        m = self.measure_periods * ppp
        tt = res.time[-m - 1:-1]
        e = np.exp(-2j * np.pi * f * tt)
        y = np.asarray(res[self.output])[-m - 1:-1]
        if self.src is not None:
            u = np.asarray(res[self.src_output])[-m - 1:-1]
        else:
            u = self.amplitude * np.sin(2 * np.pi * f * tt)
        Y, U = np.mean(y * e), np.mean(u * e)
        return Y / U, None


def settle_times(lin, f_Hz, eps: float = 1e-3, cap: float = 120.0) -> np.ndarray:
    """Time for the start transient of a sine run to fall below ``eps`` × the steady
    response, per frequency, from the modes of the linearisation: mode i (eigenvalue λi,
    residue ri of the input–output path) starts at about |ri / (jω − λi)| and decays as
    exp(Re λi t). Modes the path does not see (ri ≈ 0) and modes that do not decay are
    ignored; at most ``cap`` seconds."""
    f = np.atleast_1d(np.asarray(f_Hz, dtype=float))
    A, B, C, D = lin.scaled()
    if not len(A):
        return np.zeros(len(f))
    lam, V = np.linalg.eig(A)
    try:
        if np.linalg.cond(V) > 1e12:
            raise np.linalg.LinAlgError("defective")
        r = (C[0] @ V) * np.linalg.solve(V, B[:, 0])
    except np.linalg.LinAlgError:
        stable = -lam.real[lam.real < -1e-9]
        t = min(8.0 / float(np.min(stable)), cap) if len(stable) else 0.0
        return np.full(len(f), t)
    out = np.zeros(len(f))
    for k, fk in enumerate(f):
        s = 2j * np.pi * fk
        G = abs(np.sum(r / (s - lam)) + D[0, 0])
        for li, ri in zip(lam, r):
            if li.real < -1e-9 and abs(ri) > 0:
                a = abs(ri) / abs(s - li) / (eps * max(G, 1e-300))
                if a > 1:
                    out[k] = max(out[k], math.log(a) / -li.real)
    return np.minimum(out, cap)


def bode_sweep(model: Model, input: str, output: str, f_Hz, *, params: dict | None = None,
               amplitude: float | None = None, settle_periods: int = 3,
               measure_periods: int = 2, points_per_period: int = 200,
               t_settle: float | None = None, jobs: int = 1, backend: str | None = None,
               progress: bool | None = None, rtol: float | None = None,
               atol: float | None = None, excitation: str = "auto", ideal=None
               ) -> BodeResult:
    """Large-signal frequency response by sine simulations (module docstring).

    ``amplitude``: sine amplitude in input units (default: the source's own, or, when
    the sine is injected, 10 % of |θ0| or 1 if θ0 = 0). Each point simulates
    ``max(settle_periods, t_settle·f)`` periods to settle, then ``measure_periods``
    periods for the harmonic, sampled ``points_per_period`` times per period.
    ``t_settle`` [s] (a number or one per frequency) defaults to :func:`settle_times` of
    the linearisation at the start point (transient below 0.1 % of the response).
    ``excitation``: ``"auto"``, ``"source"`` (require a sine source) or ``"inject"``.
    ``jobs``/``backend`` as in :func:`sweep`; ``ideal`` as in :func:`bode_linear`.
    """
    params = dict(params or {})
    meta = _ideal_meta(model, ideal, input, params)
    f = np.atleast_1d(np.asarray(f_Hz, dtype=float))
    out_var = output_name(model, output)
    src = None if excitation == "inject" else find_sine_source(model, input, params=params)
    if excitation == "source" and src is None:
        raise NetlistError(f"no sine source has its offset set by '{input}'",
                           file=model.netlist.file,
                           hint="add a sine source, or use excitation='inject'")
    if src is not None:
        comp, ds, src_out = src
        wave = wave_of(model, comp)
        op_params = {**params, f"{comp}.{wave.amplitude}": 0.0}
        start = wave.start and f"{comp}.{wave.start}"
        t_start = param_value(model, start, params=params) if start in model.param_names else 0.0
        inject_s = None
        amp_used = amplitude if amplitude is not None else \
            param_value(model, f"{comp}.{wave.amplitude}", params=params)
    else:
        comp, ds, src_out, wave = None, 1.0, None, None
        value, inject_s = sensitivity(model, input, params=params)
        op_params = params
        t_start = 0.0
        amp_used = amplitude if amplitude is not None else \
            (0.1 * abs(value) if value != 0 else 1.0)
    try:
        op = steady_state(model, params=op_params, t=0.0)
        x0 = op.x if len(op.x) == model.nx else None
    except SolverError:
        op, x0 = None, None
    if t_settle is None:
        t_settle = np.zeros(len(f))
        if op is not None:
            try:
                lin = linearize(model, input, output, params=op_params, op=op)
                t_settle = settle_times(lin, f)
            except (ValueError, NetlistError, np.linalg.LinAlgError):
                pass
    t_settle = np.broadcast_to(np.asarray(t_settle, dtype=float), f.shape)
    sim = {k: v for k, v in dict(rtol=rtol, atol=atol).items() if v is not None}
    task = _SinePoint(input, out_var, params, comp, amp_used if comp is None else amplitude,
                      x0, settle_periods, measure_periods, points_per_period, t_start, sim,
                      inject_s, src_out, wave)
    run_model = model
    if inject_s is not None and (backend or ("serial" if jobs <= 1 else "processes")) \
            in ("serial", "processes"):
        run_model = InjectedModel(model, input, inject_s, SineWave())
    results, info = run_tasks(run_model, task, list(zip(f, t_settle)), jobs=jobs,
                              backend=backend, progress=progress, desc="sine sweep")
    G = np.array([r[0] for r in results]) * ds
    errors = {float(fk): r[1] for fk, r in zip(f, results) if r[1]}
    return BodeResult(f, G, input, output, "sweep",
                      (model.unit(input), model.unit(output)),
                      {"amplitude": amp_used, "source": comp, "errors": errors,
                       "t_settle": np.array(t_settle), "backend": info["backend"],
                       "wall_time": info["wall_time"], "model": model.netlist.name, **meta})
