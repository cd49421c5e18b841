"""Every file a command writes, as one transaction: all of them are replaced, or none.

A command opens an :class:`Outputs` transaction, *claims* its output paths before it
runs (a path that is one of the inputs, a folder, an unwritable place or a figure in a
format matplotlib cannot write is refused at once, before any simulation), tells it the
input files once it knows them, and then writes::

    with Outputs() as out:
        out.claim(args.output, "-o")
        out.claim(args.plot, "--plot", figure=True)
        model = load_and_protect(args.netlist, out)     # out.protect(source files)
        res = model.simulate()
        res.to_csv(args.output)          # write_atomic() joins the open transaction
        plot_result(res, path=args.plot)
    # leaving the block renames every temporary into place; an exception removes them

Each file is first written in full to a hidden temporary ``.NAME.XXXXXXXX.tmp`` in the
folder of its target, and only when every output of the command is complete are they
renamed over their targets (``os.replace``, atomic per file). On any failure the
temporaries are removed and every old output stays as it was. An existing output keeps
its permission bits, and an output that is a symbolic link is written through the link
(its target is replaced, the link stays); a new file gets the umask's default mode. An
output onto the null device (``-o /dev/null``) is dropped; onto any other node that is
not a regular file (a FIFO, a socket, a device) it is refused before the run, so the node
is never replaced by a file.

Messages name the target, never a temporary: ``-o out.csv: ...``.
"""
from __future__ import annotations

import contextvars
import os
import secrets
import stat
from pathlib import Path

from .errors import UserError

_active: contextvars.ContextVar[Outputs | None] = contextvars.ContextVar(
    "sepp_net_outputs", default=None)
_formats: dict[str, str] = {}


def figure_formats() -> dict[str, str]:
    """The file formats matplotlib can write here: ``{"png": "Portable Network ..."}``."""
    if not _formats:
        import matplotlib
        matplotlib.use("Agg", force=False)
        from matplotlib.figure import Figure
        _formats.update(Figure().canvas.get_supported_filetypes())
    return _formats


def figure_format(path: str | Path) -> str:
    """The format of a figure file from its suffix (``png`` when it has none)."""
    return Path(path).suffix.lstrip(".").lower() or "png"


def check_figure(path: str | Path, flag: str = "--plot") -> None:
    """UserError unless matplotlib can write a figure in the format of ``path``."""
    fmt = figure_format(path)
    if fmt not in figure_formats():
        common = [f for f in ("png", "pdf", "svg") if f in figure_formats()]
        raise UserError(f"{flag} {path}: matplotlib cannot write '.{fmt}' figures (use "
                        f"{', '.join('.' + f for f in common)} or one of "
                        f"{', '.join(sorted(figure_formats()))})")


def same_file(a: str | Path, b: str | Path) -> bool:
    """True when ``a`` and ``b`` are one file (same path, symlink or hard link)."""
    try:
        return os.path.samefile(a, b)
    except OSError:           # one of them does not exist: compare the resolved paths
        return os.path.normcase(os.path.realpath(a)) == os.path.normcase(os.path.realpath(b))


def write_atomic(path: str | Path, data: str | bytes) -> None:
    """Write ``data`` to ``path`` through a temporary and a rename.

    Inside an open :class:`Outputs` transaction the file joins it (renamed when the
    transaction ends); otherwise it is a transaction of its own.
    """
    current = _active.get()
    if current is not None:
        current.write(path, data)
        return
    with Outputs() as out:
        out.write(path, data)


class Outputs:
    """The outputs of one command: claimed before the run, renamed together at the end."""

    def __init__(self):
        self._inputs: list[tuple[str, str]] = []        # (path, what it is)
        self._claims: dict[str, tuple[str, str]] = {}   # real target -> (flag, path given)
        self._staged: dict[str, tuple[str, str]] = {}   # real target -> (temporary, given)
        self._made_dirs: list[str] = []
        self._token = None

    # -- before the run ------------------------------------------------------------------
    def claim(self, path: str | Path | None, flag: str, figure: bool = False) -> None:
        """Reserve an output path given with ``flag``; None (flag not given) is ignored.

        UserError (exit 2) when it is an input, a folder, claimed twice, cannot be
        created, or (``figure=True``) has a format matplotlib cannot write.
        """
        if path is None:
            return
        if figure:
            check_figure(path, flag)
        real = self._target(path, flag)
        if _discards(real):
            return
        other = self._claims.get(real)
        if other is not None and other[0] != flag:
            raise UserError(f"{flag} {path}: the same file as {other[0]} {other[1]} (give "
                            "each output its own file name)")
        self._claims[real] = (flag, str(path))
        self._check_folder(real, path, flag)

    def protect(self, paths, what: str = "input") -> None:
        """Declare input files: no output may be one of them (checked now and later)."""
        if isinstance(paths, (str, os.PathLike)):
            paths = [paths]
        for p in paths:
            self._inputs.append((str(p), what))
        for real, (flag, given) in self._claims.items():
            self._refuse_input(real, given, flag)

    # -- writing -------------------------------------------------------------------------
    def write(self, path: str | Path, data: str | bytes) -> None:
        """Write ``data`` to a temporary beside ``path``; renamed by :meth:`commit`."""
        flag = self._claims.get(os.path.realpath(path), ("", ""))[0]
        real = self._target(path, flag)
        if _discards(real):                 # -o /dev/null: the output is dropped
            return
        if real in self._staged:            # written twice: the last version counts
            _unlink(self._staged.pop(real)[0])
        folder = os.path.dirname(real)
        try:
            self._make_folder(folder)
            tmp = _create_temporary(real)
        except OSError as exc:
            raise _named(exc, path) from None
        self._staged[real] = (tmp, str(path))
        try:
            _fill(tmp, real, data)
        except OSError as exc:
            raise _named(exc, path) from None

    def commit(self) -> None:
        """Rename every temporary over its target (all were written completely)."""
        staged, self._staged = self._staged, {}
        items = list(staged.items())
        for k, (real, (tmp, given)) in enumerate(items):
            try:
                os.replace(tmp, real)
            except OSError as exc:
                for _, (rest, _g) in items[k:]:
                    _unlink(rest)
                raise _named(exc, given) from None

    def discard(self) -> None:
        """Remove every temporary (and folders this transaction made); old files stay."""
        staged, self._staged = self._staged, {}
        for tmp, _ in staged.values():
            _unlink(tmp)
        for folder in reversed(self._made_dirs):
            try:
                os.rmdir(folder)
            except OSError:
                pass
        self._made_dirs = []

    def __enter__(self) -> Outputs:
        self._token = _active.set(self)
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        _active.reset(self._token)
        if exc_type is None:
            try:
                self.commit()
            except BaseException:
                self.discard()
                raise
        else:
            self.discard()

    # -- checks --------------------------------------------------------------------------
    def _target(self, path, flag: str) -> str:
        """The file really written (symlinks followed); refused if it is an input."""
        real = os.path.realpath(path)
        shown = f"{flag} {path}" if flag else str(path)
        if os.path.isdir(real):
            raise UserError(f"{shown}: is a folder (give a file name)")
        if os.path.exists(real) and not os.path.isfile(real) and not _discards(real):
            raise UserError(f"{shown}: is {_node_kind(real)}, not a regular file (give a "
                            f"file name; {os.devnull} discards an output)")
        if os.path.exists(real) and not os.access(real, os.W_OK):
            raise UserError(f"{shown}: the file is read-only (make it writable or choose "
                            "another file name)")
        self._refuse_input(real, path, flag)
        return real

    def _refuse_input(self, real: str, given, flag: str) -> None:
        for inp, what in self._inputs:
            if same_file(real, inp):
                shown = f"{flag} {given}" if flag else str(given)
                raise UserError(f"{shown}: would overwrite the {what} {inp}, refused "
                                "(choose another file name)")

    @staticmethod
    def _check_folder(real: str, given, flag: str) -> None:
        """The nearest existing ancestor folder must be a writable folder."""
        folder = os.path.dirname(real)
        while not os.path.exists(folder):
            folder = os.path.dirname(folder)
        if not os.path.isdir(folder):
            raise UserError(f"{flag} {given}: {folder} is not a folder")
        if not os.access(folder, os.W_OK | os.X_OK):
            raise UserError(f"{flag} {given}: cannot write into the folder {folder} "
                            "(permission denied)")

    def _make_folder(self, folder: str) -> None:
        missing = []
        while folder and not os.path.isdir(folder):
            missing.append(folder)
            folder = os.path.dirname(folder)
        for d in reversed(missing):
            os.mkdir(d)
            self._made_dirs.append(d)


def _discards(real: str) -> bool:
    """True for the null device: an output written there is dropped, never replaced."""
    return same_file(real, os.devnull)


def _node_kind(real: str) -> str:
    """What a file-system node that is not a regular file is, in words."""
    mode = os.stat(real).st_mode
    for test, kind in ((stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISSOCK, "a socket"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device")):
        if test(mode):
            return kind
    return "a special file"


def _create_temporary(real: str) -> str:
    """A new empty file ``.NAME.XXXXXXXX.tmp`` beside ``real`` (mode 0666 & ~umask)."""
    folder, name = os.path.split(real)
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0)
    for _ in range(100):
        tmp = os.path.join(folder, f".{name}.{secrets.token_hex(4)}.tmp")
        try:
            os.close(os.open(tmp, flags, 0o666))
            return tmp
        except FileExistsError:
            continue
    raise FileExistsError(17, "no free temporary name", real)


def _fill(tmp: str, real: str, data: str | bytes) -> None:
    """Write the data, flush it to disk, give it the mode of the file it replaces."""
    raw = data.encode() if isinstance(data, str) else data
    fd = os.open(tmp, os.O_WRONLY | getattr(os, "O_NOFOLLOW", 0))
    try:
        view = memoryview(raw)
        while view:
            view = view[os.write(fd, view):]
        os.fsync(fd)
        if os.path.exists(real):
            os.fchmod(fd, os.stat(real).st_mode & 0o7777)
    finally:
        os.close(fd)


def _named(exc: OSError, given) -> OSError:
    """The same OSError, naming the target instead of a temporary."""
    return OSError(exc.errno, exc.strerror or str(exc), str(given))


def _unlink(path: str) -> None:
    try:
        os.unlink(path)
    except FileNotFoundError:
        pass
