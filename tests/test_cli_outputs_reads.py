"""Outputs never replace a file the netlist reads, nor a node that is not a regular file.

Checked: every command that writes refuses (exit 2, before the run, the file unchanged)
an output path that is the CSV of a ``signal.CsvSource``; ``export -o`` refuses a
subsystem's file; an output onto a FIFO is refused and the FIFO stays a FIFO; an
output onto the null device is dropped (exit 0, /dev/null stays the character device).
"""
import os
import stat

import pytest

from sepp_net.cli import main

PLAYER = """\
name: player
components:
  src:  {type: signal.CsvSource, file: drive.csv}
  gain: {type: signal.Gain, k: 2}
connections:
  - [src.y, gain.u]
outputs: {y: gain.y}
simulation: {t_end: 0.05 s, output_step: 10 ms}
"""
DRIVE = "time,u\n0,0\n0.05,1\n"
SUB = """\
name: inner
components:
  src:  {type: signal.Constant, k: 1}
  gain: {type: signal.Gain, k: 2}
connections:
  - [src.y, gain.u]
outputs: {y: gain.y}
"""
OUTER = """\
name: outer
components:
  inner: {type: subsystem, file: inner.yaml}
outputs: {y: inner.gain.y}
simulation: {t_end: 0.01 s, output_step: 1 ms}
"""


@pytest.fixture
def folder(tmp_path, monkeypatch):
    (tmp_path / "player.yaml").write_text(PLAYER)
    (tmp_path / "drive.csv").write_text(DRIVE)
    (tmp_path / "inner.yaml").write_text(SUB)
    (tmp_path / "outer.yaml").write_text(OUTER)
    monkeypatch.chdir(tmp_path)
    return tmp_path


WRITERS = [["simulate", "player.yaml", "-o", "drive.csv"],
           ["sweep", "player.yaml", "--vary", "gain.k=1,2", "-o", "drive.csv"],
           ["steady", "player.yaml", "-o", "drive.csv"]]


@pytest.mark.parametrize("argv", WRITERS, ids=lambda a: " ".join(a[:1] + a[-2:]))
def test_an_output_onto_a_csv_the_netlist_reads_is_refused(folder, capsys, argv):
    """exit 2 naming the file; drive.csv keeps its bytes."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "would overwrite the file the netlist reads" in err and "drive.csv" in err, err
    assert (folder / "drive.csv").read_text() == DRIVE


def test_export_onto_a_subsystem_file_is_refused(folder, capsys):
    """export -o inner.yaml: exit 2 before any compilation; the subsystem is unchanged."""
    assert main(["export", "outer.yaml", "-o", "inner.yaml"]) == 2
    assert "would overwrite the file the netlist reads" in capsys.readouterr().err
    assert (folder / "inner.yaml").read_text() == SUB


def test_an_output_onto_a_fifo_is_refused_and_the_fifo_stays(folder, capsys):
    """A named pipe is no file to replace: exit 2, and it is still a FIFO afterwards."""
    os.mkfifo(folder / "pipe")
    assert main(["simulate", "player.yaml", "-o", "pipe"]) == 2
    assert "is a FIFO (named pipe), not a regular file" in capsys.readouterr().err
    assert stat.S_ISFIFO(os.stat(folder / "pipe").st_mode)


def test_an_output_onto_the_null_device_is_dropped(folder, capsys):
    """-o /dev/null: the run succeeds, nothing is written, /dev/null stays a device."""
    assert main(["simulate", "player.yaml", "-o", os.devnull]) == 0
    assert stat.S_ISCHR(os.stat(os.devnull).st_mode)
    assert not list(folder.glob(".*.tmp"))
