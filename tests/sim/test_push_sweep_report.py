"""The push-sweep report: the largest force recovered per direction, from episode records."""

from __future__ import annotations

import json
import math

import pytest

from coexistence.errors import ParameterError
from coexistence.sim.push_sweep_report import (
    direction_limits,
    main,
    markdown_table,
    read_episodes,
)


def _episode(direction, force, phase, fell, error=None):
    return {
        "params": {"direction": direction, "force": force, "phase": phase},
        "metrics": {} if error else {"fell": fell},
        "error": error,
    }


def _sweep():
    # direction 0: recovered up to 20 N at both phases, 30 N only at phase 1, 40 N never
    out = [_episode(0.0, f, p, False) for f in (10.0, 20.0) for p in (0, 1)]
    out += [_episode(0.0, 30.0, 0, True), _episode(0.0, 30.0, 1, False)]
    out += [_episode(0.0, 40.0, 0, True), _episode(0.0, 40.0, 1, True)]
    # direction pi/2: 10 N fails once (an error counts as a fall), 20 N recovered everywhere
    half = math.pi / 2
    out += [_episode(half, 10.0, 0, False), _episode(half, 10.0, 1, None, error="boom")]
    out += [_episode(half, 20.0, p, False) for p in (0, 1)]
    return out


def test_every_phase_and_some_phase_limits():
    limits = {round(x.direction, 6): x for x in direction_limits(_sweep())}
    forward, left = limits[0.0], limits[round(math.pi / 2, 6)]
    assert (forward.every_phase_n, forward.some_phase_n, forward.tried_max_n) == (20, 30, 40)
    assert (forward.episodes, forward.falls) == (8, 3)
    # a failure at a smaller force bounds the guaranteed figure, whatever follows
    assert (left.every_phase_n, left.some_phase_n) == (0.0, 20.0)
    assert left.falls == 1


def test_table_marks_the_saturated_figure_and_gives_velocity_jumps():
    limits = {"nao": direction_limits(_sweep())}
    table = markdown_table(limits, 0.1, {"nao": 5.0})
    assert "| 0 deg | 2.0 N s (0.40 m/s) | 3.0 N s (0.60 m/s) |" in table
    assert "| 90 deg | 0.0 N s (0.00 m/s) | 2.0+ N s (0.40 m/s) |" in table


def test_reads_a_campaign_folder_and_refuses_a_bad_argument(tmp_path, capsys):
    lines = "\n".join(json.dumps(e) for e in _sweep())
    (tmp_path / "episodes.jsonl").write_text(lines + "\n")
    assert len(read_episodes(tmp_path)) == 12
    main([f"nao={tmp_path}", "--plot", str(tmp_path / "polar.png")])
    assert (tmp_path / "polar.png").stat().st_size > 0
    assert "nao: 12 episodes, 4 falls" in capsys.readouterr().out
    with pytest.raises(ParameterError, match="robot=folder"):
        main([str(tmp_path)])
    with pytest.raises(ParameterError, match=r"no episodes\.jsonl"):
        read_episodes(tmp_path / "missing")
