"""Short records of the test stand for the diagnosis tests of the default run (the slow
tests diagnose the whole 28.5 s record)."""
import re
from pathlib import Path

STAND = Path(__file__).resolve().parent.parent / "netlists" / "test_stand.yaml"


def short_stand(folder, t_end: float) -> Path:
    """netlists/test_stand.yaml with its run cut at ``t_end`` [s], written into ``folder``:
    the same reference sequence up to there (steps to 2, 6, 5.5 V by 9.5 s, down to 1 V
    at 9.54 s, the triangle from 13 s). Data synthesized from it are a short record; a
    diagnosis of the stand on them simulates only that span (the data's time base)."""
    text, n = re.subn(r"t_end: 28\.5 s", f"t_end: {t_end:g} s", STAND.read_text())
    assert n == 1, "netlists/test_stand.yaml: its simulation block changed"
    path = Path(folder) / f"test_stand_{t_end:g}s.yaml"
    path.write_text(text)
    return path


def cut_record(csv, t_end: float) -> Path:
    """Keep the header and the rows of ``csv`` up to time ``t_end`` [s] (the first column),
    in place: a short record of data made from the whole stand."""
    path = Path(csv)
    head, *rows = path.read_text().splitlines()
    kept = [r for r in rows if float(r.split(",", 1)[0]) <= t_end + 1e-9]
    assert 0 < len(kept) < len(rows), f"{path}: no row after {t_end} s to cut"
    path.write_text("\n".join([head, *kept]) + "\n")
    return path
