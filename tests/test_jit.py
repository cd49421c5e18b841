"""JIT (sepp_net/jit.py): compiled runs equal plain runs, and compiled libraries are cached.

The model is built from hand-written components (test_analysis_parts), so the test needs
no component library: a mass-spring-damper (states) and a resistor divider whose middle
node is an algebraic variable (z), so both the ODE and the algebraic part go through the
compiled library. Each compile of this model takes gcc about 0.3 s.
"""
import os
import subprocess
import sys
import warnings

import numpy as np
import pytest

import sepp_net
import test_analysis_parts  # noqa: F401  (registers the atest.* components)
from sepp_net import jit

TESTS = os.path.dirname(os.path.abspath(__file__))


def build():
    """A mass on a spring-damper (states) and a resistor divider whose middle node is
    algebraic (z), from the hand-written components of test_analysis_parts."""
    net = sepp_net.Netlist("jit_test")
    net.add("mass", "atest.Mass", m=0.5, x0=0.1)
    net.add("sd", "atest.SpringDamper", d=1.0)
    net.connect("mass.flange", "sd.flange")
    net.add("hi", "atest.PressureSource", p=3e5)
    net.add("lo", "atest.PressureSource", p=1e5)
    net.add("r1", "atest.Resistor", G=1e-8)
    net.add("r2", "atest.Resistor", G=3e-8)
    net.connect("hi.port", "r1.a")
    net.connect("r1.b", "r2.a")
    net.connect("r2.b", "lo.port")
    return net


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("SEPP_NET_CACHE", str(folder))
    jit.forget_loaded()
    yield folder
    jit.forget_loaded()


needs_cc = pytest.mark.skipif(jit.find_compiler() is None, reason="no C compiler")


@needs_cc
def test_jit_run_equals_plain_run_and_second_compile_is_a_cache_hit(cache):
    model = sepp_net.compile(build())
    assert model.dae.counts["algebraic variables"] >= 1
    plain = model.simulate(t_end=1.0, output_step=0.01, rtol=1e-8, atol=1e-9)
    fast = model.simulate(t_end=1.0, output_step=0.01, rtol=1e-8, atol=1e-9, jit=True)
    for name in ("mass.x", "mass.v", "r1.b.p", "sd.flange.f"):
        np.testing.assert_allclose(fast[name], plain[name], rtol=0, atol=1e-8 * max(
            1.0, np.abs(plain[name]).max()))
    info = jit.last_info(model.dae_function)
    assert info is not None and not info.cache_hit and info.compile_time > 0
    assert os.path.isfile(info.path) and os.path.dirname(info.path) == str(cache)

    # another process-like start: forget what is loaded; a new compile of the same
    # netlist finds the library on disk and runs no compiler
    jit.forget_loaded()
    model2 = sepp_net.compile(build())
    again = model2.simulate(t_end=1.0, output_step=0.01, rtol=1e-8, atol=1e-9, jit=True)
    info2 = jit.last_info(model2.dae_function)
    assert info2.cache_hit and info2.compile_time == 0 and info2.key == info.key
    np.testing.assert_allclose(again["mass.x"], fast["mass.x"], rtol=0, atol=1e-12)
    # in the same process the loaded library is reused: no file access at all
    assert jit.compile_function(model2.dae_function) is jit.compile_function(model2.dae_function)


@needs_cc
def test_a_new_process_hits_the_cache(cache):
    """Two fresh processes: the first compiles, the second only loads.

    Both run with the same PYTHONHASHSEED: the key is a hash of the compiled DAE, so the
    hit needs the compiler to produce the same DAE in both processes.
    """
    code = (
        f"import sys; sys.path.insert(0, {TESTS!r})\n"
        "import sepp_net, test_jit\nfrom sepp_net import jit\n"
        "m = sepp_net.compile(test_jit.build())\n"
        "jit.compile_function(m.dae_function)\n"
        "i = jit.last_info(m.dae_function)\n"
        "print(i.key, i.cache_hit)\n")
    env = {**os.environ, "SEPP_NET_CACHE": str(cache), "PYTHONHASHSEED": "0"}
    outs = []
    for _ in range(2):
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             env=env, timeout=60)
        assert out.returncode == 0, out.stderr
        outs.append(out.stdout.split())
    assert outs[0][1] == "False" and outs[1] == [outs[0][0], "True"]


@needs_cc
def test_flags_and_parameters(cache):
    model = sepp_net.compile(build())
    f = model.dae_function
    k1 = jit.model_key(f, jit.find_compiler(), jit.parse_flags(True))
    k2 = jit.model_key(f, jit.find_compiler(), jit.parse_flags("-O2"))
    assert k1 != k2
    # parameters stay parameters: one library serves every value
    r_plain = model.simulate(t_end=0.5, params={"sd.k": 400.0, "hi.p": 4e5})
    r_jit = model.simulate(t_end=0.5, params={"sd.k": 400.0, "hi.p": 4e5}, jit=True)
    np.testing.assert_allclose(r_jit["mass.x"], r_plain["mass.x"], rtol=0, atol=1e-8)
    np.testing.assert_allclose(r_jit["r1.b.p"], r_plain["r1.b.p"], rtol=1e-10)
    assert len(list(cache.glob("*.so"))) == 1


def test_without_a_compiler_the_run_falls_back_with_one_notice(cache, monkeypatch):
    monkeypatch.setattr(jit, "find_compiler", lambda: None)
    monkeypatch.setattr(jit, "_warned", False)
    model = sepp_net.compile(build())
    plain = model.simulate(t_end=0.2)
    with pytest.warns(RuntimeWarning, match="JIT unavailable") as rec:
        res = model.simulate(t_end=0.2, jit=True)
    assert len([w for w in rec if "JIT" in str(w.message)]) == 1
    np.testing.assert_array_equal(res["mass.x"], plain["mass.x"])
    with warnings.catch_warnings():
        warnings.simplefilter("error")         # the notice is given once per process
        model.simulate(t_end=0.3, jit=True)
    assert not cache.exists() or not list(cache.glob("*.so"))


def test_a_failing_compiler_falls_back(cache, monkeypatch):
    monkeypatch.setenv("SEPP_NET_CC", "false")     # exists, exits 1
    monkeypatch.setattr(jit, "_warned", False)
    model = sepp_net.compile(build())
    with pytest.warns(RuntimeWarning, match="failed"):
        res = model.simulate(t_end=0.2, jit=True)
    assert np.isfinite(res["mass.x"]).all()


@needs_cc
def test_jacobian_blocks(cache):
    """'states' (simulate): x and z blocks exact; 'all': every block exact."""
    import casadi as ca
    model = sepp_net.compile(build())
    f = model.dae_function
    args = [0.1, [0.05, -0.2], [2.1e5, 300.0], model.param_vector(), []]
    ref = [np.array(v) for v in f.jacobian()(*args, *f(*args))]
    for mode in ("states", "all"):
        ext = jit.compile_function(f, derivatives=mode)
        got = [np.array(v) for v in ext.jacobian()(*args, *ext(*args))]
        names = f.jacobian().name_out()
        for name, a, b in zip(names, ref, got):
            if mode == "all" or name.endswith(("_x", "_z")):
                np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-300, err_msg=name)
    assert jit.last_info(f, derivatives="all").key != jit.last_info(f).key
    del ca
