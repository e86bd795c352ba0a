"""The index page of a campaign directory: its episodes with their verdicts.

A campaign directory holds ``episodes.jsonl``, one JSON object per line with at least
``index`` (int), ``params`` (object), ``passed`` (bool), ``error`` (string or null) and
``metrics`` (object), optionally ``verdicts`` (list of {name, passed, detail}) and ``run_dir``
(the episode's run directory, relative to the campaign directory or absolute; without it,
``episodes/NNNNN/run`` where ``coexistence campaign`` keeps the outputs). A torn last line (an
interrupted write) is skipped. The page ``index.html`` lists the episodes, links each one with a
run directory to its ``replay.html``, and counts passed, failed and errored episodes; it shows
the campaign's name and description (``summary.json``) and its ``plots/*.png`` when present.
"""

from __future__ import annotations

import html
import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from coexistence.errors import ScenarioError

EPISODES = "episodes.jsonl"
INDEX = "index.html"
#: Metrics shown as columns when an episode has them.
SHOWN_METRICS = (
    "min_zmp_margin_m",
    "collision",
    "fell",
    "final_state",
    "min_separation_m",
    "wall_time_s",
)


@dataclass(frozen=True)
class Episode:
    """One line of ``episodes.jsonl``."""

    index: int
    params: Mapping[str, Any]
    passed: bool
    error: str | None
    metrics: Mapping[str, Any] = field(default_factory=dict)
    run_dir: Path | None = None
    failed_checks: tuple[str, ...] = ()

    @property
    def verdict(self) -> str:
        """``error`` when it raised, else ``passed`` or ``failed``."""
        if self.error:
            return "error"
        return "passed" if self.passed else "failed"


def is_campaign(folder: str | Path) -> bool:
    """Whether ``folder`` is a campaign directory (it has ``episodes.jsonl``)."""
    return (Path(folder) / EPISODES).is_file()


def read_episodes(folder: str | Path) -> tuple[Episode, ...]:
    """The episodes of campaign ``folder``, in file order.

    Raises:
        ScenarioError: the file is missing, a line is not a JSON object, or a required key is
            missing or of the wrong type (the message names the line and the key).
    """
    path = Path(folder) / EPISODES
    if not path.is_file():
        raise ScenarioError(str(path), "", "missing: expected a campaign's episodes.jsonl")
    episodes = []
    lines = path.read_text(encoding="utf-8").splitlines()
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        where = f"{path}:{number}"
        try:
            entry = json.loads(line)
        except json.JSONDecodeError as error:
            if number == len(lines):
                break  # torn last line
            raise ScenarioError(where, "", f"not valid JSON: {error}") from error
        if not isinstance(entry, dict):
            raise ScenarioError(where, "", f"expected a JSON object, got {type(entry).__name__}")
        episodes.append(_episode(where, entry, Path(folder)))
    return tuple(episodes)


def _episode(where: str, entry: dict[str, Any], folder: Path) -> Episode:
    expected = {"index": int, "params": dict, "passed": bool, "metrics": dict}
    for key, kind in expected.items():
        if key not in entry:
            raise ScenarioError(where, key, f"missing; the line has {sorted(entry)}")
        value = entry[key]
        if not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
            raise ScenarioError(where, key, f"expected {kind.__name__}, got {value!r}")
    if "error" not in entry:
        raise ScenarioError(where, "error", f"missing; the line has {sorted(entry)}")
    error = entry["error"]
    if error is not None and not isinstance(error, str):
        raise ScenarioError(where, "error", f"expected a string or null, got {error!r}")
    run_dir = entry.get("run_dir")
    if run_dir is not None and not isinstance(run_dir, str):
        raise ScenarioError(where, "run_dir", f"expected a string or null, got {run_dir!r}")
    if run_dir:
        p = Path(run_dir)
        resolved: Path | None = p if p.is_absolute() else folder / p
    else:
        kept = folder / "episodes" / f"{entry['index']:05d}" / "run"
        resolved = kept if kept.is_dir() else None
    verdicts = entry.get("verdicts") or []
    if not isinstance(verdicts, list) or not all(isinstance(v, dict) for v in verdicts):
        raise ScenarioError(where, "verdicts", f"expected a list of objects, got {verdicts!r}")
    failed = tuple(str(v.get("name", "?")) for v in verdicts if v.get("passed") is False)
    return Episode(
        entry["index"], entry["params"], entry["passed"], error, entry["metrics"], resolved, failed
    )


def _value(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}" if math.isfinite(value) else str(value)
    if isinstance(value, dict):
        return ", ".join(f"{k} {_value(v)}" for k, v in value.items())
    return json.dumps(value) if not isinstance(value, str) else value


def render_index(folder: str | Path, episodes: tuple[Episode, ...], pages: set[int]) -> str:
    """The HTML of the index; ``pages`` holds the episodes whose replay page exists."""
    root = Path(folder)
    counts = {v: sum(e.verdict == v for e in episodes) for v in ("passed", "failed", "error")}
    params = sorted({k for e in episodes for k in e.params})
    metrics = [m for m in SHOWN_METRICS if any(m in e.metrics for e in episodes)]
    head = "".join(f"<th>{html.escape(c)}</th>" for c in ["episode", "verdict", *params, *metrics])
    rows = []
    for e in episodes:
        if e.index in pages and e.run_dir is not None:
            href = os.path.relpath(e.run_dir / "replay.html", root)
            label = f'<a href="{html.escape(Path(href).as_posix())}">{e.index}</a>'
        else:
            label = str(e.index)
        first_line = e.error.strip().splitlines()[0] if e.error and e.error.strip() else ""
        verdict = e.verdict + (f": {html.escape(first_line)}" if first_line else "")
        if e.failed_checks:
            verdict += "<br>" + "<br>".join(html.escape(c) for c in e.failed_checks)
        cells = [label, f'<td class="{e.verdict}">{verdict}</td>']
        cells += [html.escape(_value(e.params.get(k, ""))) for k in params]
        cells += [html.escape(_value(e.metrics.get(m, ""))) for m in metrics]
        rows.append(
            "<tr>" + "".join(c if c.startswith("<td") else f"<td>{c}</td>" for c in cells) + "</tr>"
        )
    style = (Path(__file__).with_name("static") / "replay.css").read_text(encoding="utf-8")
    about = _summary_json(root)
    name = about.get("campaign") if isinstance(about.get("campaign"), str) else None
    title = html.escape(f"{name or root.resolve().name}: campaign")
    description = about.get("description")
    described = f"<p>{html.escape(description)}</p>" if isinstance(description, str) else ""
    plots = "".join(
        f'<img src="{html.escape(p.relative_to(root).as_posix())}" alt="{html.escape(p.stem)}" '
        'width="420">'
        for p in sorted((root / "plots").glob("*.png"))
    )
    summary = (
        f"{len(episodes)} episodes: {counts['passed']} passed, {counts['failed']} failed, "
        f"{counts['error']} errors"
    )
    return f"""<!DOCTYPE html>
<html lang="en">
<head><meta charset="utf-8"><title>{title}</title><style>
{style}
</style></head>
<body>
<header><h1>{title}</h1>{described}<p id="summary">{summary}</p></header>
<table id="episodes">
<thead><tr>{head}</tr></thead>
<tbody>
{chr(10).join(rows)}
</tbody>
</table>
<p class="plots">{plots}</p>
</body>
</html>
"""


def _summary_json(root: Path) -> dict[str, Any]:
    """``summary.json`` of the campaign (name, description), {} when absent or unreadable."""
    try:
        content = json.loads((root / "summary.json").read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError):
        return {}
    return content if isinstance(content, dict) else {}


def write_campaign_pages(folder: str | Path) -> tuple[Path, list[Path]]:
    """Write a replay page into every episode's run directory that has a run, then the
    campaign's ``index.html``; returns the index and the replay pages."""
    from coexistence.export.replay_page import write_replay_page
    from coexistence.export.run_data import TRAJECTORY, load_run

    root = Path(folder)
    episodes = read_episodes(root)
    pages: list[Path] = []
    with_page: set[int] = set()
    for e in episodes:
        if e.run_dir is not None and (e.run_dir / TRAJECTORY).is_file():
            pages.append(write_replay_page(load_run(e.run_dir)))
            with_page.add(e.index)
    index = root / INDEX
    index.write_text(render_index(root, episodes, with_page), encoding="utf-8")
    return index, pages
