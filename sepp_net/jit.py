"""Compile a model's DAE to C once, cache the shared library, load it for every run.

``model.simulate(jit=True)`` (CLI: ``sepp-net simulate --jit``) calls :func:`compiled_dae`.
It generates C for the DAE function and its Jacobian with CasADi's ``CodeGenerator``,
compiles it with the C compiler into a shared library named by a hash of the model, and
loads it with ``casadi.external``. The integrator is built from that external Function,
so creating another integrator (another output grid, a segment after a breakpoint, a new
process) costs a ``dlopen`` and nothing else.

Why not the integrator option ``jit``: CasADi then regenerates and recompiles the
functions at every ``ca.integrator(...)`` (0.5-1 s for the closed loop, 10+ s for large
networks), under a temporary name that defeats caching compilers, and it writes its
sources into the current directory.

The library holds two functions:

- ``dae``: (t, x, z, p, u) -> (ode, alg, quad, zero), the model's ``dae_function``;
- ``jac_dae``: its Jacobian in CasADi's naming convention (``casadi.external`` looks the
  derivative up by that name), with the blocks w.r.t. x and z only: that is all IDAS
  uses, and the blocks w.r.t. the parameters would make the library several times
  larger (ten times at 50 axes). Each block is ``ca.jacobian(output, input)``, which is
  what IDAS builds from an SX model itself, so a compiled run reproduces the plain run to
  the last bit (with ``Function.jacobian()`` the rounding differs and the trajectories
  differ at the level of the tolerances). The loaded function therefore declares its
  inputs t and p non-differentiable; ``compile_function(f, derivatives="all")`` builds
  the full Jacobian for code that needs parameter sensitivities.

Cache key: SHA-256 of ``dae_function.serialize()``, the CasADi version, the compiler
and its flags, and :data:`FORMAT` (bumped when the generated code changes). The cache
folder is ``$SEPP_NET_CACHE`` or ``~/.cache/sepp-net``; delete it at any time. Several
processes may compile the same model at once: a lock file makes one of them compile while
the others wait, and the library is written under a temporary name and renamed.

Compiler: ``$SEPP_NET_CC``, else ``$CC``, else ``gcc``, else ``cc``. Without one,
:func:`compiled_dae` warns in one line and returns the plain function (the run is then
just slower). ``jit=True`` compiles with ``-O1`` (as fast as ``-O3`` on the thesis
models and quicker to compile); a string gives the flags, e.g. ``jit="-O3 -march=native"``.
"""
from __future__ import annotations

import hashlib
import os
import shlex
import shutil
import subprocess
import tempfile
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import casadi as ca

FORMAT = "sepp-net-jit-3"
DEFAULT_FLAGS = ("-O1",)
JAC_FLAGS = ("-O0",)          # the Jacobian: rarely called, compiled fast


@dataclass
class JitInfo:
    """What the last :func:`compiled_dae` did for a function (see :func:`last_info`)."""
    key: str
    path: str
    cache_hit: bool          # the library was already on disk (no compiler run)
    compile_time: float      # s spent generating C and compiling (0 on a hit)
    load_time: float         # s spent loading the library
    codegen_time: float = 0.0


_loaded: dict[str, ca.Function] = {}          # key -> external Function (per process)
_by_function: dict[tuple, tuple[ca.Function, str]] = {}   # (id(f), flags, derivs) -> (f, key)
_info: dict[str, JitInfo] = {}
_warned = False


def cache_dir() -> Path:
    """The folder of compiled libraries: ``$SEPP_NET_CACHE`` or ``~/.cache/sepp-net``."""
    env = os.environ.get("SEPP_NET_CACHE")
    return Path(env).expanduser() if env else Path.home() / ".cache" / "sepp-net"


def find_compiler() -> list[str] | None:
    """The C compiler command (a list, as for subprocess), or None when there is none."""
    for env in ("SEPP_NET_CC", "CC"):
        cmd = os.environ.get(env)
        if cmd:
            words = shlex.split(cmd)
            if words and shutil.which(words[0]):
                return words
    for name in ("gcc", "cc", "clang"):
        if shutil.which(name):
            return [name]
    return None


def parse_flags(jit) -> tuple[str, ...]:
    """``True`` -> the default flags; a string -> its words (``"-O3 -march=native"``)."""
    if jit is True or jit is None or (isinstance(jit, str) and not jit.strip()):
        return DEFAULT_FLAGS
    if isinstance(jit, str):
        return tuple(shlex.split(jit))
    return tuple(str(f) for f in jit)


def model_key(function: ca.Function, compiler: list[str], flags: tuple[str, ...],
              derivatives: str = "states") -> str:
    h = hashlib.sha256()
    for part in (FORMAT, ca.__version__, " ".join(compiler), " ".join(flags),
                 " ".join(JAC_FLAGS), derivatives):
        h.update(part.encode())
        h.update(b"\0")
    h.update(function.serialize().encode())
    return h.hexdigest()[:24]


def state_inputs(function: ca.Function) -> tuple[int, ...]:
    """Indices of the inputs named x and z (the DAE scheme); all inputs otherwise."""
    names = function.name_in()
    idx = tuple(i for i, n in enumerate(names) if n in ("x", "z"))
    return idx if idx else tuple(range(function.n_in()))


def jacobian_function(function: ca.Function, wrt=None) -> ca.Function:
    """``jac_<name>`` with the signature of ``function.jacobian()``, block by block.

    ``wrt``: indices of the inputs to differentiate (default: all); the blocks of the
    other inputs are structurally zero. Each block is ``ca.jacobian(output, input)``.
    """
    ref = function.jacobian()
    args = ref.sx_in()
    n_in = function.n_in()
    wrt = range(n_in) if wrt is None else set(wrt)
    outs = function.call(args[:n_in])
    blocks = []
    for o in outs:
        for i, a in enumerate(args[:n_in]):
            blocks.append(ca.jacobian(o, a) if i in wrt else ca.SX(o.numel(), a.numel()))
    jac = ca.Function(ref.name(), args, blocks, ref.name_in(), ref.name_out())
    for k in range(jac.n_out()):   # casadi.external trusts these shapes: check them
        if jac.size_out(k) != ref.size_out(k):
            return ref
    return jac


def _generate_and_compile(function: ca.Function, compiler, flags, key: str, folder: Path,
                          wrt=None) -> float:
    """Write C into a private temp folder, compile, rename into place. Returns codegen s.

    The DAE function (called at every IDAS residual) is compiled with ``flags``; its
    Jacobian (called at a few percent of the steps, and three to four times larger) with
    :data:`JAC_FLAGS`, in a second gcc process running at the same time, then both
    objects are linked into one library.
    """
    lib = folder / f"{key}.so"
    with tempfile.TemporaryDirectory(dir=folder, prefix=f".{key}-") as tmp:
        t0 = time.perf_counter()
        units = []
        for tag, fun, fl in (("f", function, flags),
                             ("j", jacobian_function(function, wrt), JAC_FLAGS)):
            gen = ca.CodeGenerator(f"sepp_{tag}{key}.c", {"with_header": False})
            gen.add(fun)
            units.append((gen.generate(tmp + os.sep), fl))
        codegen = time.perf_counter() - t0
        procs, objs = [], []
        for src, fl in units:
            obj = src[:-2] + ".o"
            cmd = [*compiler, *fl, "-fPIC", "-c", src, "-o", obj]
            procs.append((cmd, subprocess.Popen(cmd, stdout=subprocess.PIPE,
                                                stderr=subprocess.STDOUT, text=True)))
            objs.append(obj)
        for cmd, proc in procs:
            out, _ = proc.communicate()
            if proc.returncode != 0:
                raise RuntimeError(f"{' '.join(cmd[:2])} ... failed: {out.strip()[:500]}")
        out = Path(tmp) / f"sepp_{key}.so"
        cmd = [*compiler, "-shared", *objs, "-o", str(out), "-lm"]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0 or not out.exists():
            raise RuntimeError(f"linking failed: {(proc.stderr or proc.stdout).strip()[:500]}")
        os.replace(out, lib)
    return codegen


class _Lock:
    """An exclusive lock file (fcntl); a no-op where fcntl does not exist."""

    def __init__(self, path: Path):
        self.path, self.fh = path, None

    def __enter__(self):
        try:
            import fcntl
        except ImportError:
            return self
        self.fh = open(self.path, "w")
        fcntl.flock(self.fh, fcntl.LOCK_EX)
        return self

    def __exit__(self, *exc):
        if self.fh is not None:
            import fcntl
            fcntl.flock(self.fh, fcntl.LOCK_UN)
            self.fh.close()


def compile_function(function: ca.Function, jit=True, derivatives: str = "states") -> ca.Function:
    """The compiled (external) twin of ``function``, from the cache or compiled now.

    ``derivatives="states"`` (what IDAS needs, and what ``simulate`` uses): the library's
    Jacobian has the blocks w.r.t. x and z only; derivatives w.r.t. t and p of the
    returned function are declared absent (``is_diff_in``) and come out as zero, so do
    not take parameter sensitivities through it. ``derivatives="all"``: the full
    Jacobian (2-10x larger, slower to compile), correct for sensitivities w.r.t. p.

    Raises RuntimeError when no compiler is found or compilation fails; see
    :func:`compiled_dae` for the forgiving variant used by ``simulate``.
    """
    if derivatives not in ("states", "all"):
        raise ValueError(f"derivatives must be 'states' or 'all', not {derivatives!r}")
    flags = parse_flags(jit)
    mkey = (id(function), " ".join(flags), derivatives)
    memo = _by_function.get(mkey)
    if memo is not None and memo[0] is function and memo[1] in _loaded:
        return _loaded[memo[1]]
    compiler = find_compiler()
    if compiler is None:
        raise RuntimeError("no C compiler found (gcc, cc, clang; or set SEPP_NET_CC)")
    key = model_key(function, compiler, flags, derivatives)
    wrt = state_inputs(function) if derivatives == "states" else None
    ext = _loaded.get(key)
    if ext is None:
        folder = cache_dir()
        folder.mkdir(parents=True, exist_ok=True)
        lib = folder / f"{key}.so"
        hit, t_compile, t_codegen = True, 0.0, 0.0
        with _Lock(folder / f"{key}.lock"):
            if not lib.exists():
                hit = False
                t0 = time.perf_counter()
                t_codegen = _generate_and_compile(function, compiler, flags, key, folder, wrt)
                t_compile = time.perf_counter() - t0
        t0 = time.perf_counter()
        opts = {}
        if wrt is not None:
            opts["is_diff_in"] = [i in wrt for i in range(function.n_in())]
        try:
            ext = ca.external(function.name(), str(lib), opts)
        except RuntimeError:        # a damaged file in the cache: rebuild it once
            lib.unlink(missing_ok=True)
            return compile_function(function, jit, derivatives)
        _info[key] = JitInfo(key, str(lib), hit, t_compile, time.perf_counter() - t0, t_codegen)
        _loaded[key] = ext
    if len(_by_function) > 64:
        _by_function.clear()
    _by_function[mkey] = (function, key)
    return ext


def compiled_dae(function: ca.Function, jit=True) -> ca.Function:
    """``compile_function`` for ``simulate(jit=...)``: the plain function when it cannot.

    Without a compiler (or when compiling fails) this warns once, in one line, and
    returns ``function`` unchanged, so the run goes on without JIT.
    """
    global _warned
    try:
        return compile_function(function, jit)
    except RuntimeError as exc:
        if not _warned:    # one line: a pseudo file name has no source line to show
            warnings.warn_explicit(f"JIT unavailable, running without it ({exc})",
                                   RuntimeWarning, "sepp-net", 0)
            _warned = True
        return function


def last_info(function: ca.Function, jit=True, derivatives: str = "states") -> JitInfo | None:
    """How ``function`` was last obtained in this process: hit or miss, times, path."""
    memo = _by_function.get((id(function), " ".join(parse_flags(jit)), derivatives))
    return _info.get(memo[1]) if memo else None


def forget_loaded() -> None:
    """Drop the per-process memo (the next call loads from the disk cache again)."""
    _loaded.clear()
    _by_function.clear()
    _info.clear()
