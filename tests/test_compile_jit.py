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
from test_cli_errors import GOOD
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
        "import sepp_net, test_compile_jit\nfrom sepp_net import jit\n"
        "m = sepp_net.compile(test_compile_jit.build())\n"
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


# -- a cache that is damaged, unwritable, attacked or left behind by a crash -------------
SCRIPT = (f"import sys, warnings; sys.path.insert(0, {TESTS!r})\n"
          "import sepp_net, test_compile_jit\nfrom sepp_net import jit\n"
          "m = sepp_net.compile(test_compile_jit.build())\n"
          "r = m.simulate(t_end=0.2, jit=True)\n"
          "i = jit.last_info(m.dae_function)\n"
          "print(i.path if i else '-', float(r['mass.x'][-1]))\n")



def run_script(cache, **env):
    """A fresh process that simulates the test model with jit=True."""
    env = {**os.environ, "SEPP_NET_CACHE": str(cache), "PYTHONHASHSEED": "0", **env}
    return subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                          env=env, timeout=120)


def damage_library(lib: str, how: str, in_place: bool = True) -> None:
    """Truncate, flip a byte, drop the record or empty the file. ``in_place=False``
    writes the damaged copy under a new inode (a library this process has mapped must
    not change under it)."""
    if how == "no_record":
        os.unlink(lib + ".sha256")
        return
    data = bytearray(open(lib, "rb").read())
    if how == "truncate":
        data = data[:len(data) * 7 // 10]     # past the headers: dlopen maps it
    elif how == "flip":                  # same size, one byte changed
        data[len(data) // 2] ^= 0xFF
    else:
        data = bytearray()
    if in_place:
        with open(lib, "r+b") as fh:
            fh.write(data)
            fh.truncate()
    else:
        with open(lib + ".new", "wb") as fh:
            fh.write(data)
        os.replace(lib + ".new", lib)


@needs_cc
def test_a_truncated_library_is_rebuilt_not_mapped(cache):
    """A truncated library mapped by dlopen kills the process with SIGBUS; the size and
    SHA-256 record written after the compile keeps it from being loaded: the next run
    (a fresh process) rebuilds it, warns in one line and gives the same trajectory."""
    first = run_script(cache)
    assert first.returncode == 0, first.stderr
    lib, x_end = first.stdout.split()
    size = os.path.getsize(lib)
    assert jit.library_ok(jit.Path(lib))
    damage_library(lib, "truncate")
    assert not jit.library_ok(jit.Path(lib))
    again = run_script(cache)
    assert again.returncode == 0, (again.returncode, again.stderr)
    warned = [ln for ln in again.stderr.splitlines() if "damaged" in ln]
    assert len(warned) == 1 and lib in warned[0], again.stderr
    assert again.stdout.split() == [lib, x_end]
    assert jit.library_ok(jit.Path(lib)) and os.path.getsize(lib) == size


@needs_cc
@pytest.mark.parametrize("how", ["flip", "no_record", "empty"])
def test_a_damaged_library_is_rebuilt_with_one_warning(cache, how):
    """Same size but another checksum, no record, or an empty file: each is rebuilt
    (one warning), and the rebuilt library gives the same run as the first."""
    model = sepp_net.compile(build())
    first = model.simulate(t_end=0.2, jit=True)
    lib = jit.last_info(model.dae_function).path
    damage_library(lib, how, in_place=False)
    jit.forget_loaded()
    model = sepp_net.compile(build())         # as in a new process: nothing loaded
    with pytest.warns(RuntimeWarning, match="damaged") as rec:
        again = model.simulate(t_end=0.2, jit=True)
    assert len(rec) == 1
    info = jit.last_info(model.dae_function)
    assert not info.cache_hit and info.path == lib and jit.library_ok(jit.Path(lib))
    np.testing.assert_array_equal(again["mass.x"], first["mass.x"])


def test_an_unwritable_cache_runs_without_jit_and_exits_0(tmp_path):
    """A cache folder that cannot be created (its parent is a file: refused even for
    root) is not a user error: the command runs the plain model, warns in one line."""
    (tmp_path / "tank.yaml").write_text(GOOD)
    blocker = tmp_path / "not_a_folder"
    blocker.write_text("")
    env = {**os.environ, "SEPP_NET_CACHE": str(blocker / "cache")}
    out = subprocess.run([sys.executable, "-m", "sepp_net.cli", "simulate",
                          str(tmp_path / "tank.yaml"), "--jit", "-o", str(tmp_path / "o.csv")],
                         capture_output=True, text=True, env=env, timeout=120)
    assert out.returncode == 0, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "JIT unavailable" in lines[0] and "cache" in lines[0], lines
    assert (tmp_path / "o.csv").read_text().startswith("time,")


@needs_cc
def test_the_lock_file_is_not_followed_through_a_symlink(cache):
    """A symlink planted at KEY.lock must not truncate (or lock) the file it points to:
    the lock is opened with O_NOFOLLOW, the compile is refused, the run falls back."""
    model = sepp_net.compile(build())
    f = model.dae_function
    key = jit.model_key(f, jit.find_compiler(), jit.parse_flags(True))
    cache.mkdir(parents=True)
    victim = cache.parent / "victim.txt"
    victim.write_text("precious\n")
    os.symlink(victim, cache / f"{key}.lock")
    with pytest.raises(jit.JitError, match="lock file"):
        jit.compile_function(f)
    assert victim.read_text() == "precious\n"
    assert not list(cache.glob("*.so"))


@needs_cc
def test_build_folders_of_a_killed_process_are_removed_by_the_next_build(cache, tmp_path):
    """A process killed while its compiler runs leaves .KEY-XXXX behind; the next build
    removes it because nobody holds KEY.lock any more. A folder whose lock is held (a
    build in progress) is kept."""
    slow_cc = tmp_path / "slow_cc"
    slow_cc.write_text("#!/bin/sh\nsleep 60\n")
    slow_cc.chmod(0o755)
    env = {**os.environ, "SEPP_NET_CACHE": str(cache), "SEPP_NET_CC": str(slow_cc)}
    proc = subprocess.Popen([sys.executable, "-c", SCRIPT], env=env, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        import time
        deadline = time.monotonic() + 60
        while not list(cache.glob(".*-*/*.c")) and time.monotonic() < deadline:
            time.sleep(0.1)
    finally:
        os.killpg(proc.pid, 9)
        proc.wait()
    left = list(cache.glob(".*-*"))
    assert len(left) == 1 and left[0].is_dir()
    # a build in progress elsewhere: its lock is held, its folder must survive
    busy_key = "b" * 24
    busy = cache / f".{busy_key}-inprogress"
    busy.mkdir()
    import fcntl
    fd = os.open(cache / f"{busy_key}.lock", os.O_RDWR | os.O_CREAT)
    fcntl.flock(fd, fcntl.LOCK_EX)
    try:
        jit.compile_function(sepp_net.compile(build()).dae_function)
        assert not left[0].exists()
        assert busy.is_dir()
    finally:
        os.close(fd)
    assert [p.name for p in cache.glob(".*-*")] == [busy.name]


def test_find_compiler_ignores_a_malformed_variable(monkeypatch):
    """An unbalanced quote in $CC is not a command: the search goes on (no traceback)."""
    monkeypatch.setenv("SEPP_NET_CC", '"gcc')
    monkeypatch.setenv("CC", "")
    found = jit.find_compiler()
    assert found is None or found[0] in ("gcc", "cc", "clang")
