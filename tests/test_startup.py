"""Start-up: ``import sepp_net`` pulls in only what a run needs, and the unit registry's
definition cache never stops a run.

Each check runs a fresh interpreter (``sys.modules`` of this test process already holds
whatever other tests imported)."""
import json
import os
import subprocess
import sys

import pytest


def fresh(code: str, **env) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env={**os.environ, **env}, timeout=120)


def test_import_does_not_load_plotting_or_scipy_solvers():
    """After ``import sepp_net`` none of matplotlib, scipy.sparse, scipy.optimize,
    scipy.integrate, scipy.interpolate is in sys.modules (they load where used:
    plotting, calibration, the matching of compile)."""
    out = fresh("import sys, json, sepp_net; print(json.dumps(sorted(m for m in sys.modules "
                "if m.split('.')[0] == 'matplotlib' or m.startswith(('scipy.sparse', "
                "'scipy.optimize', 'scipy.integrate', 'scipy.interpolate')))))")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout) == []


@pytest.mark.parametrize("kind", ["file", "readonly"])
def test_unusable_unit_cache_falls_back_to_parsing(tmp_path, kind):
    """With $SEPP_NET_CACHE a plain file (no folder can be made under it) or a read-only
    folder, sepp_net still converts units: '7 bar' is 7e5 Pa, '50 cm^3' is 5e-5 m^3."""
    target = tmp_path / "cache"
    if kind == "file":
        target.write_text("not a folder")
    else:
        target.mkdir()
        target.chmod(0o500)
    if kind == "readonly" and os.access(target, os.W_OK):   # root ignores permissions
        target.chmod(0o700)
        target = tmp_path / "cache-file"
        target.write_text("not a folder")
    out = fresh("from sepp_net.units import to_si; print(to_si('7 bar', 'Pa'), "
                "to_si('50 cm^3', 'm^3'))", SEPP_NET_CACHE=str(target))
    target.chmod(0o700) if target.is_dir() else None
    assert out.returncode == 0, out.stderr
    assert [float(v) for v in out.stdout.split()] == [7e5, pytest.approx(5e-5, rel=1e-15)]


def test_unit_cache_gives_the_same_conversions(tmp_path):
    """A registry read from the cache converts exactly as one parsed from the definitions:
    the second process (warm cache) prints the same SI values as the first (cold)."""
    code = ("from sepp_net.units import to_si; print(repr([to_si(s, u) for s, u in "
            "[('7 bar', 'Pa'), ('20 degC', 'K'), ('1/60 Hz', '1/s'), ('7 mm^2', 'm^2'), "
            "('50 W/(m^2*K)', 'W/(m^2*K)'), ('1 NL', 'kg')]]))")
    cold = fresh(code, SEPP_NET_CACHE=str(tmp_path))
    warm = fresh(code, SEPP_NET_CACHE=str(tmp_path))
    assert cold.returncode == warm.returncode == 0, cold.stderr + warm.stderr
    assert (tmp_path / "pint").is_dir() and any((tmp_path / "pint").iterdir())
    assert cold.stdout == warm.stdout
