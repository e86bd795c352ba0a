"""coexistence export / view / run --export through the command line (coexistence.cli.main)."""

from __future__ import annotations

import threading
import urllib.request
from pathlib import Path

import pytest

from coexistence.cli import main
from coexistence.errors import ParameterError
from coexistence.export.rerun_writer import rerun_available
from coexistence.export.serve import make_server, serve
from tests.export.test_replay_page import write_campaign


def test_export_each_format_to_its_default_place(fullbody_run: Path, tmp_path: Path) -> None:
    import shutil

    run_dir = tmp_path / "run"
    shutil.copytree(fullbody_run, run_dir)
    assert main(["export", str(run_dir), "--format", "mcap"]) == 0
    assert (run_dir / "run.mcap").stat().st_size > 0
    assert main(["export", str(run_dir), "--format", "rosbag2"]) == 0
    assert (run_dir / "rosbag2" / "metadata.yaml").is_file()
    out = tmp_path / "elsewhere" / "x.mcap"
    assert main(["export", str(run_dir), "--format", "mcap", "--out", str(out)]) == 0
    assert out.is_file()
    if rerun_available():
        assert main(["export", str(run_dir), "--format", "rerun"]) == 0
        assert (run_dir / "run.rrd").is_file()


def test_export_of_a_missing_run_is_a_named_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "metrics.json").write_text("{}")
    assert main(["export", str(tmp_path), "--format", "mcap"]) == 2
    assert "trajectory.npz" in capsys.readouterr().err


def test_view_run_and_campaign(framework_run: Path, tmp_path: Path) -> None:
    assert main(["view", str(framework_run)]) == 0
    assert (framework_run / "replay.html").is_file()
    folder = write_campaign(tmp_path / "campaign", framework_run)
    assert main(["view", str(folder)]) == 0
    assert (folder / "index.html").is_file()


def test_run_with_export(tmp_path: Path) -> None:
    out = tmp_path / "walk"
    code = main(
        [
            "run",
            "ismpc_straight",
            "--out",
            str(out),
            "--quiet",
            "--duration",
            "1.0",
            "--export",
            "mcap",
            "--export",
            "rosbag2",
        ]
    )
    assert code in (0, 1)  # 1 s may fail the scenario's expectations: exported all the same
    assert (out / "run.mcap").is_file() and (out / "rosbag2" / "metadata.yaml").is_file()


def test_serve_on_localhost_stops_by_itself(framework_run: Path) -> None:
    main(["view", str(framework_run)])
    server = make_server(framework_run, 0)
    host, port = server.server_address[:2]
    assert host == "127.0.0.1"
    thread = threading.Thread(target=serve, args=(server, 5.0))
    thread.start()
    try:
        with urllib.request.urlopen(f"http://{host}:{port}/replay.html", timeout=5) as response:
            assert response.status == 200 and b'id="run-data"' in response.read()
    finally:
        server.shutdown()
        thread.join(timeout=10)
    assert not thread.is_alive()


def test_serve_refuses_bad_input(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match="not a directory"):
        make_server(tmp_path / "nowhere")
    with pytest.raises(ParameterError, match="port"):
        make_server(tmp_path, 70000)


def test_view_serve_through_the_cli_ends_at_its_timeout(
    framework_run: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(["view", str(framework_run), "--serve", "--port", "0", "--timeout", "0.5"])
    assert code == 0
    out = capsys.readouterr().out
    assert "serving" in out and "http://127.0.0.1:" in out and "/replay.html" in out


def test_rerun_without_rerun_sdk_says_which_extra(
    fullbody_run: Path,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    import coexistence.export.rerun_writer as rerun_writer

    monkeypatch.setattr(rerun_writer, "rerun_available", lambda: False)
    out = tmp_path / "x.rrd"
    assert main(["export", str(fullbody_run), "--format", "rerun", "--out", str(out)]) == 2
    assert "pip install 'coexistence[rerun]'" in capsys.readouterr().err
    assert not out.exists()
