"""The two kinds of failure a user sees: a mistake in their input, and a solver failure."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Problem:
    """One mistake: where (file, line, component/port), what is wrong, and a hint."""
    message: str
    file: str | None = None
    line: int | None = None
    where: str | None = None
    hint: str | None = None

    def __str__(self) -> str:
        loc = self.file or "<netlist>"            # FILE:LINE, or FILE where no line is known
        loc += f":{self.line}" if self.line is not None else ""
        where = f" {self.where}:" if self.where else ""
        hint = f" ({self.hint})" if self.hint else ""
        return _one_line(f"{loc}:{where} {self.message}{hint}")


def _one_line(text: str) -> str:
    """A problem is one line: control characters (a newline in a name) are escaped."""
    return "".join(c if c.isprintable() or c == " " else c.encode("unicode_escape").decode()
                   for c in text)


class NetlistError(Exception):
    """One or more mistakes in a netlist (or in parameters given to a model)."""

    def __init__(self, problems: list[Problem] | Problem | str, **kw):
        if isinstance(problems, str):
            problems = [Problem(problems, **kw)]
        elif isinstance(problems, Problem):
            problems = [problems]
        self.problems = list(problems)
        super().__init__("\n".join(map(str, self.problems)))


class SolverError(RuntimeError):
    """The integrator failed: at what time, which states misbehave, and what to try."""

    def __init__(self, message: str, time: float | None = None, culprits: list[str] = (),
                 hint: str = "", partial=None):
        self.time, self.culprits, self.hint, self.partial = time, list(culprits), hint, partial
        parts = [message]
        if time is not None:
            parts.append(f"at t = {time:.6g} s")
        if culprits:
            parts.append("misbehaving: " + ", ".join(culprits))
        text = "; ".join(parts)
        if hint:
            text += f" (try: {hint})"
        super().__init__(text)


class Problems:
    """Collects problems and raises them together, so a user sees every mistake at once."""

    def __init__(self):
        self.items: list[Problem] = []

    def add(self, message, file=None, line=None, where=None, hint=None):
        self.items.append(Problem(message, file, line, where, hint))

    def raise_if_any(self):
        if self.items:
            raise NetlistError(self.items)


def nearest(name: str, known, docs: dict[str, str] | None = None) -> str | None:
    """The known name a mistyped ``name`` most likely meant: of the same component's
    names, the one whose own name or doc has most of the mistyped words, whole or as a
    prefix (``cyl.position`` -> ``cyl.x``, "rod position"; ``cyl.rod_velocity`` ->
    ``cyl.v``, "rod velocity", not ``cyl.x``), the closer spelling among equals; else
    the closest spelling of all."""
    import difflib
    comp, _, leaf = name.rpartition(".")
    typed = _words(leaf)
    best, best_key = None, (0, 0.0)
    for other in known:
        o_comp, _, o_leaf = other.rpartition(".")
        if o_comp != comp or other == name:
            continue
        said = _words(o_leaf) | _words((docs or {}).get(other, ""))
        hits = sum(any(w == d or (len(w) >= 3 and d.startswith(w)) for d in said)
                   for w in typed)
        hits += len(leaf) >= 2 and o_leaf.lower().startswith(leaf.lower())
        key = (hits, difflib.SequenceMatcher(None, leaf, o_leaf).ratio())
        if hits and key > best_key:
            best, best_key = other, key
    if best is not None:
        return best
    close = difflib.get_close_matches(name, list(known), n=1)
    return close[0] if close else None


_NOT_WORDS = {"the", "and", "for", "from", "into", "with", "its", "per"}


def _words(text: str) -> set[str]:
    """The words of a name or a doc (lower case, three letters or more)."""
    import re
    return {w for w in re.findall(r"[a-z]+", text.lower()) if len(w) >= 3} - _NOT_WORDS


def unknown_name(name: str, known, what: str) -> KeyError:
    """A KeyError for a variable missing from ``what``, with the closest known names."""
    import difflib
    close = difflib.get_close_matches(name, list(known), n=3)
    return KeyError(f"no variable '{name}' in {what}"
                    + (f"; did you mean {', '.join(close)}?" if close else ""))


class UserError(Exception):
    """A mistake in the command line or in input files (exit 2); its message is one line
    (a newline in a value given on the command line is escaped, as in a Problem)."""

    def __str__(self) -> str:
        return _one_line(super().__str__())
