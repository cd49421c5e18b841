"""The verdict of a diagnosis: is what is left of the residual only noise?

After the last round, the final model's residual on every sample is judged:

* **explained**: the cost is at the noise level (<= ``NOISE_COST``, 1 = the noise) and
  every signal's residual is white: its lag-1 autocorrelation (:func:`lag1`) is at
  most ``WHITE_LAG1`` (white noise gives about 0; a model error, smooth over many
  samples, gives close to 1);
* **partly explained**: effects were added and cut the cost to at most
  ``PARTLY_GAP`` of the nominal's, and what is left is within ``PARTLY_COST`` (a
  residual RMS of 10 noise standard deviations), but it is not noise;
* **unexplained**: anything else: the library has no effect that explains the
  residual (or none the round budget reached).

Whatever the verdict, the windows and signals the final model still misses (found by
:func:`.localise.localise` on the final residual) are named, and an added effect is
**flagged** when a fitted value sits at a bound of its range, or when the model with it
fits a compared signal worse than the nominal model did (a bound of 0 of a parameter
fitted at 0 is no flag: that part of the effect is absent, like dV_B = 0 of a dead
volume at port A only; a Stribeck excess df = 0 simply loses to Coulomb friction by its
extra parameters). The gap ratio (final /
nominal cost) is reported with the verdict, never alone: a small ratio on a large cost
is not an explanation.
"""
from __future__ import annotations

import numpy as np

NOISE_COST = 1.5        # a cost at the noise level
WHITE_LAG1 = 0.3        # ... with residuals this white (lag-1 autocorrelation)
PARTLY_GAP = 0.5        # added effects that halve the cost explain part of the gap ...
PARTLY_COST = 100.0     # ... if what is left is within 10 noise sigma RMS
WORSE = 1.05            # a signal's mean r^2 this much above the nominal's: worse


def lag1(e: np.ndarray) -> float:
    """Lag-1 autocorrelation of a residual about its mean (0 for an empty or constant
    one): sum (e_i - m)(e_(i+1) - m) / sum (e_i - m)^2."""
    e = np.asarray(e, float) - np.mean(e) if len(e) else np.zeros(0)
    den = float(e @ e)
    return float(e[:-1] @ e[1:] / den) if len(e) > 2 and den > 0 else 0.0


def flags(added: list[dict], steps: list[dict], nominal_ms: dict) -> list[dict]:
    """Flags of the added effects: ``added[i]`` (report entries) with ``steps[i]``:
    {"ms": per-signal mean r^2 with effects 0..i (fit grid), "at_bound": [params]}."""
    out = []
    for a, st in zip(added, steps):
        params = a.get("params", {})
        for p in st.get("at_bound", []):
            if p in params and abs(params[p]) < 1e-300:
                continue        # at 0: that part of the effect is absent (dV_B = 0)
            out.append({"effect": a["effect"], "at": a["at"], "kind": "at_bound",
                        "param": p, "text": f"{a['effect']} at {a['at']}: {p} sits at a "
                                            "bound of its range (the fit wants more)"})
        for s, v in st["ms"].items():
            if v > WORSE * nominal_ms[s]:
                out.append({"effect": a["effect"], "at": a["at"], "kind": "worse",
                            "signal": s, "text": f"{a['effect']} at {a['at']}: {s} fits "
                            f"worse than the nominal model (mean r^2 {nominal_ms[s]:.4g}"
                            f" -> {v:.4g})"})
    return out


def assess(exp, baseline: dict, final: dict, final_sim: dict, findings: list,
           added: list, flagged: list, stop: str) -> dict:
    """The verdict (module docstring) and what supports it; ``stop``: why the rounds
    ended ("noise", "not significant", "max effects")."""
    white = {s: lag1(exp.data.columns[s] - final_sim[s]) for s in exp.signals}
    gap = final["cost"] / baseline["cost"] if baseline["cost"] > 0 else 1.0
    noise = final["cost"] <= NOISE_COST and all(abs(r) <= WHITE_LAG1 for r in white.values())
    if noise:
        verdict = "explained"
    elif added and gap <= PARTLY_GAP and final["cost"] <= PARTLY_COST:
        verdict = "partly explained"
    else:
        verdict = "unexplained"
    return {"verdict": verdict, "cost": final["cost"], "gap_ratio": gap, "lag1": white,
            "noise_level": noise, "unexplained": [] if noise else findings,
            "flags": flagged, "stop": stop,
            "message": _message(verdict, final["cost"], gap, findings, stop, noise)}


def _message(verdict, cost, gap, findings, stop, noise) -> str:
    head = f"verdict: {verdict} (cost {cost:.4g}, 1 = the noise; gap ratio {gap:.3g})"
    if noise:
        return head + ": the residual is at the noise level"
    where = "; ".join(f"{f['signal']} {f['t_start']:.2f}-{f['t_end']:.2f} s ({f['regime']})"
                      for f in findings[:6]) or "spread over the whole record"
    why = ("the round budget (--max-effects) was used up: more rounds may explain more"
           if stop == "max effects" else
           "the library has no effect that explains it (none of the candidates tried "
           "lowers the score significantly)")
    return f"{head}; left unexplained: {where}; {why}"


def writable(assessment: dict) -> str | None:
    """None if a repaired netlist may be written, else why not."""
    if assessment["verdict"] != "explained":
        return assessment["message"]
    if assessment["flags"]:
        return "flagged: " + "; ".join(f["text"] for f in assessment["flags"])
    return None
