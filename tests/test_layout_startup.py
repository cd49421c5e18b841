"""Start-up: ``import sepp_net`` and the ``check`` and ``simulate`` commands pull in only
what they need, and the unit registry's definition cache never stops a run.

Each check runs a fresh interpreter (``sys.modules`` of this test process already holds
whatever other tests imported)."""
import json
import os
import subprocess
import sys
from pathlib import Path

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


def test_check_and_simulate_commands_do_not_load_graph_plot_or_table_libraries(tmp_path):
    """`sepp-net check` and `sepp-net simulate -o out.csv` (no figure asked for) leave
    networkx, matplotlib, pandas and the scipy solvers unimported: networkx alone cost
    `check` about 0.2 s of CPU in a new process (it now counts the connection sets with
    sepp_net.graphs); the CSV has the closed loop's 10 s on its 1 ms grid."""
    net = Path(__file__).resolve().parent.parent / "netlists" / "closed_loop.yaml"
    out = fresh("import sys, json\nfrom sepp_net.cli import main\n"
                f"codes = [main(['check', {str(net)!r}]), "
                f"main(['simulate', {str(net)!r}, '-o', {str(tmp_path / 'o.csv')!r}])]\n"
                "heavy = sorted(m for m in sys.modules if m.split('.')[0] in "
                "('networkx', 'matplotlib', 'pandas') or m.startswith(('scipy.sparse', "
                "'scipy.optimize', 'scipy.integrate', 'scipy.interpolate')))\n"
                "print(json.dumps([codes, heavy]))")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout.strip().splitlines()[-1]) == [[0, 0], []]
    assert len((tmp_path / "o.csv").read_text().splitlines()) == 1 + 10001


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
