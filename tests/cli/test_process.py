"""The ``coexistence`` process as a shell sees it: a bad file gives one line and exit 2 (no
traceback), Ctrl-C one line and exit 130, a closed stdout (``| head``) nothing at all."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from coexistence.cli import EXIT_BROKEN_PIPE, EXIT_INTERRUPTED

ENV = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}


def coexistence(*args: str | Path) -> list[str]:
    return [sys.executable, "-m", "coexistence.cli", *(str(a) for a in args)]


def test_a_bad_file_gives_one_line_and_exit_2(tmp_path: Path) -> None:
    binary = tmp_path / "image.toml"
    binary.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR")
    proc = subprocess.run(
        coexistence("run", binary, "--out", tmp_path / "out"),
        capture_output=True,
        text=True,
        env=ENV,
        timeout=120,
    )
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert str(binary) in proc.stderr and "UTF-8" in proc.stderr
    assert not (tmp_path / "out").exists()


def test_ctrl_c_ends_the_run_with_one_line_and_exit_130(tmp_path: Path) -> None:
    proc = subprocess.Popen(
        coexistence("run", "ismpc_straight", "--out", tmp_path / "out", "--duration", "300"),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=ENV,
    )
    assert proc.stderr is not None
    first = proc.stderr.readline()  # the first progress line: the run has started
    assert first.startswith("ismpc_straight:"), first
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == EXIT_INTERRUPTED
    assert "Traceback" not in err
    assert err.strip().splitlines()[-1] == "coexistence: interrupted"
    assert not (tmp_path / "out" / "metrics.json").exists()


def test_a_closed_stdout_ends_quietly(tmp_path: Path) -> None:
    read, write = os.pipe()
    os.close(read)  # the reader is gone before the first line (`| head -0`)
    try:
        proc = subprocess.run(
            coexistence("scenarios"), stdout=write, stderr=subprocess.PIPE, env=ENV, timeout=120
        )
    finally:
        os.close(write)
    assert proc.returncode == EXIT_BROKEN_PIPE
    assert proc.stderr == b""
