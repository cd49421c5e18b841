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
processes may compile the same model at once: a lock file ``KEY.lock`` (opened without
following symlinks) makes one of them compile while the others wait. The build runs in
a private folder ``.KEY-XXXX`` of the cache; the library is renamed to ``KEY.so`` and
then its size and SHA-256 to ``KEY.so.sha256`` (last, so a library without a matching
record is never trusted). A cached library is loaded only when its size and checksum
match the record: a truncated or altered file is rebuilt (with a one-line warning), never
mapped (a truncated shared library would kill the process with SIGBUS). Build folders
left by a killed process are removed by the next build (their key's lock is free).
Any cache problem that cannot be repaired (an unwritable folder, a failing compiler)
makes :func:`compiled_dae` warn in one line and run the plain model.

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

FORMAT = "sepp-net-jit-4"     # 4: libraries carry a size and checksum record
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
    """The C compiler command (a list, as for subprocess), or None when there is none:
    ``$SEPP_NET_CC``, else ``$CC``, else ``gcc``, ``cc``, ``clang`` on the PATH. The one
    place the project looks for a compiler."""
    for env in ("SEPP_NET_CC", "CC"):
        try:
            words = shlex.split(os.environ.get(env) or "")
        except ValueError:            # unbalanced quotes: not a usable command
            continue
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


class JitError(RuntimeError):
    """The JIT cannot give a compiled function (no compiler, a failed build, the cache)."""


def _generate_and_compile(function: ca.Function, compiler, flags, key: str, folder: Path,
                          wrt=None) -> float:
    """Write C into a private temp folder, compile, rename into place. Returns codegen s.

    The DAE function (called at every IDAS residual) is compiled with ``flags``; its
    Jacobian (called at a few percent of the steps, and three to four times larger) with
    :data:`JAC_FLAGS`, in a second gcc process running at the same time, then both
    objects are linked into one library. The library is renamed into place first, its
    record (size and SHA-256) last.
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
        objs = _compile_units(compiler, units)
        out = Path(tmp) / f"sepp_{key}.so"
        cmd = [*compiler, "-shared", *objs, "-o", str(out), "-lm"]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0 or not out.exists():
            raise JitError(f"linking failed: {(proc.stderr or proc.stdout).strip()[:500]}")
        record = Path(tmp) / "record"
        record.write_text(_record(out))
        os.replace(out, lib)
        os.replace(record, _record_path(lib))
    return codegen


def _compile_units(compiler, units) -> list[str]:
    """Compile the C files at once (one process each); kill them all if one fails."""
    procs, objs = [], []
    try:
        for src, fl in units:
            obj = src[:-2] + ".o"
            cmd = [*compiler, *fl, "-fPIC", "-c", src, "-o", obj]
            procs.append((cmd, subprocess.Popen(cmd, stdout=subprocess.PIPE,
                                                stderr=subprocess.STDOUT, text=True)))
            objs.append(obj)
        for cmd, proc in procs:
            out, _ = proc.communicate()
            if proc.returncode != 0:
                raise JitError(f"{' '.join(cmd[:2])} ... failed: {out.strip()[:500]}")
    finally:
        for _, proc in procs:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    return objs


# -- the record of a library: size and SHA-256 -------------------------------------------
def _record_path(lib: Path) -> Path:
    return lib.with_name(lib.name + ".sha256")


def _record(lib: Path) -> str:
    h = hashlib.sha256()
    with open(lib, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return f"{os.path.getsize(lib)} {h.hexdigest()}\n"


def library_ok(lib: Path) -> bool:
    """True when ``lib`` is a regular file (not a link) whose size and SHA-256 match
    the record written after its compile; a truncated library is never loaded."""
    try:
        if lib.is_symlink() or not lib.is_file() or _record_path(lib).is_symlink():
            return False
        size, digest = _record_path(lib).read_text().split()
        return int(size) == os.path.getsize(lib) and _record(lib).split()[1] == digest
    except (OSError, ValueError):
        return False


def _remove_stale_builds(folder: Path, own_key: str) -> None:
    """Remove build folders ``.KEY-*`` nobody works in: their key's lock is free (a
    process that was killed while compiling), or ours (we hold it)."""
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return
    for entry in entries:
        name = entry.name
        if not (name.startswith(".") and "-" in name and entry.is_dir(follow_symlinks=False)):
            continue
        key = name[1:].split("-", 1)[0]
        if len(key) != len(own_key):
            continue
        if key == own_key or _Lock.is_free(folder / f"{key}.lock", entry.path):
            shutil.rmtree(entry.path, ignore_errors=True)


class _Lock:
    """An exclusive lock file (fcntl, opened without following symlinks); where fcntl
    does not exist, a no-op."""

    STALE_SECONDS = 600.0      # without fcntl: a build folder this old is abandoned

    def __init__(self, path: Path):
        self.path, self.fd = path, None

    def __enter__(self):
        try:
            import fcntl
        except ImportError:
            return self
        try:
            self.fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o600)
        except OSError as exc:
            raise JitError(f"cannot open the lock file {self.path}: "
                           f"{exc.strerror or exc}") from None
        fcntl.flock(self.fd, fcntl.LOCK_EX)
        return self

    def __exit__(self, *exc):
        if self.fd is not None:
            import fcntl
            fcntl.flock(self.fd, fcntl.LOCK_UN)
            os.close(self.fd)
            self.fd = None

    @classmethod
    def is_free(cls, path: Path, build_dir: str) -> bool:
        """Nobody holds the lock ``path`` (so nobody builds in ``build_dir``)."""
        try:
            import fcntl
        except ImportError:
            return time.time() - os.stat(build_dir).st_mtime > cls.STALE_SECONDS
        try:
            fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW)
        except FileNotFoundError:
            return True
        except OSError:
            return False
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            return False
        finally:
            os.close(fd)
        return True


def compile_function(function: ca.Function, jit=True, derivatives: str = "states") -> ca.Function:
    """The compiled (external) twin of ``function``, from the cache or compiled now.

    ``derivatives="states"`` (what IDAS needs, and what ``simulate`` uses): the library's
    Jacobian has the blocks w.r.t. x and z only; derivatives w.r.t. t and p of the
    returned function are declared absent (``is_diff_in``) and come out as zero, so do
    not take parameter sensitivities through it. ``derivatives="all"``: the full
    Jacobian (2-10x larger, slower to compile), correct for sensitivities w.r.t. p.

    Raises :class:`JitError` (a RuntimeError) when no compiler is found, compilation
    fails or the cache folder cannot be written; see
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
        raise JitError("no C compiler found (gcc, cc, clang; or set SEPP_NET_CC)")
    key = model_key(function, compiler, flags, derivatives)
    wrt = state_inputs(function) if derivatives == "states" else None
    ext = _loaded.get(key)
    if ext is None:
        ext = _load_or_build(function, compiler, flags, key, wrt)
        _loaded[key] = ext
    if len(_by_function) > 64:
        _by_function.clear()
    _by_function[mkey] = (function, key)
    return ext


def _load_or_build(function, compiler, flags, key: str, wrt) -> ca.Function:
    """The library of ``key`` from the cache (checked) or built now, loaded."""
    folder = cache_dir()
    lib = folder / f"{key}.so"
    hit, t_compile, t_codegen = True, 0.0, 0.0
    if not library_ok(lib):
        try:
            folder.mkdir(mode=0o700, parents=True, exist_ok=True)     # private: it runs code
        except OSError as exc:
            raise JitError(f"cache folder {folder}: {exc.strerror or exc}") from None
        with _Lock(folder / f"{key}.lock"):
            if not library_ok(lib):          # another process may have built it meanwhile
                if lib.exists() or lib.is_symlink():
                    _warn(f"JIT cache: {lib} is damaged (size or checksum); rebuilding it")
                hit = False
                t0 = time.perf_counter()
                try:
                    _remove_stale_builds(folder, key)
                    for stale in (lib, _record_path(lib)):
                        stale.unlink(missing_ok=True)
                    t_codegen = _generate_and_compile(function, compiler, flags, key,
                                                      folder, wrt)
                except OSError as exc:
                    raise JitError(f"cache folder {folder}: {exc.strerror or exc}") from None
                t_compile = time.perf_counter() - t0
    t0 = time.perf_counter()
    opts = {}
    if wrt is not None:
        opts["is_diff_in"] = [i in wrt for i in range(function.n_in())]
    try:
        ext = ca.external(function.name(), str(lib), opts)
    except RuntimeError as exc:
        raise JitError(f"cannot load {lib}: {str(exc).strip().splitlines()[-1]}") from None
    _info[key] = JitInfo(key, str(lib), hit, t_compile, time.perf_counter() - t0, t_codegen)
    return ext


def _warn(message: str) -> None:
    """One line on stderr (a pseudo file name: there is no source line to show)."""
    warnings.warn_explicit(message, RuntimeWarning, "sepp-net", 0)


def compiled_dae(function: ca.Function, jit=True) -> ca.Function:
    """``compile_function`` for ``simulate(jit=...)``: the plain function when it cannot.

    Without a compiler (or when compiling fails) this warns once, in one line, and
    returns ``function`` unchanged, so the run goes on without JIT.
    """
    global _warned
    try:
        return compile_function(function, jit)
    except RuntimeError as exc:
        if not _warned:
            first = (str(exc).strip().splitlines() or ["unknown error"])[0]
            _warn(f"JIT unavailable, running without it ({first})")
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
