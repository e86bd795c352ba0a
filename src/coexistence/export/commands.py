"""The ``export`` and ``view`` subcommands, and ``run --export``.

- ``coexistence export RUN_DIR --format mcap|rosbag2|rerun [--out PATH]``: default
  ``RUN_DIR/run.mcap``, ``RUN_DIR/rosbag2/`` (a bag is a directory), ``RUN_DIR/run.rrd``;
- ``coexistence view DIR [--serve [--port N] [--timeout S]]``: ``DIR/replay.html`` for a run
  directory; for a campaign directory (``episodes.jsonl``) a replay page per kept episode and
  ``DIR/index.html``; ``--serve`` serves DIR on 127.0.0.1 until Ctrl-C.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import Any

from coexistence.errors import UnknownChoiceError

SCENARIO_HELP = (
    "the scenario file the run ran (its obstacles, people and safety thresholds; default: "
    "metrics.json, a scenario.toml beside the run, or the shipped scenario of its name)"
)
#: format -> default output name inside the run directory.
DEFAULT_OUTPUT = {"mcap": "run.mcap", "rosbag2": "rosbag2", "rerun": "run.rrd"}
FORMATS = tuple(DEFAULT_OUTPUT)


def _writer(fmt: str) -> Callable[[Any, Path], Path]:
    if fmt == "mcap":
        from coexistence.export.mcap_writer import write_mcap

        return write_mcap
    if fmt == "rosbag2":
        from coexistence.export.rosbag2_writer import write_rosbag2

        return write_rosbag2
    if fmt == "rerun":
        from coexistence.export.rerun_writer import write_rerun

        return write_rerun
    raise UnknownChoiceError("export format", fmt, FORMATS)


def export_run(
    run_dir: str | Path,
    fmt: str,
    out: str | Path | None = None,
    scenario_file: str | Path | None = None,
) -> Path:
    """Export the run in ``run_dir`` (of ``scenario_file``, if known) to format ``fmt`` (one of
    :data:`FORMATS`)."""
    from coexistence.export.run_data import load_run

    writer = _writer(fmt)
    target = Path(out) if out is not None else Path(run_dir) / DEFAULT_OUTPUT[fmt]
    return writer(load_run(run_dir, scenario_file), target)


def view(folder: str | Path, scenario_file: str | Path | None = None) -> Path:
    """Write the replay page of a run directory (of ``scenario_file``, if known), or the pages
    and index of a campaign; returns the page to open."""
    from coexistence.export.campaign_index import is_campaign, write_campaign_pages

    if is_campaign(folder):
        index, _ = write_campaign_pages(folder)
        return index
    from coexistence.export.replay_page import write_replay_page
    from coexistence.export.run_data import load_run

    return write_replay_page(load_run(folder, scenario_file))


def _cmd_export(args: argparse.Namespace) -> int:
    path = export_run(args.run_dir, args.format, args.out, args.scenario)
    print(f"wrote {path}")
    return 0


def _cmd_view(args: argparse.Namespace) -> int:
    page = view(args.dir, args.scenario)
    print(f"wrote {page}")
    if args.serve:
        from coexistence.export.serve import HOST, make_server, serve

        server = make_server(args.dir, args.port)
        url = f"http://{HOST}:{server.server_port}/{page.name}"
        print(f"serving {args.dir} on {url} (Ctrl-C stops)", flush=True)
        serve(server, args.timeout)
    return 0


def add_parsers(sub: Any) -> None:
    """Add ``export`` and ``view`` to the subcommands ``sub`` of the ``coexistence`` parser."""
    export = sub.add_parser(
        "export",
        help="export a run to MCAP (Foxglove), a ROS 2 bag or a Rerun recording",
        description=(
            "Export a run directory to MCAP with Foxglove schemas (RUN_DIR/run.mcap), a ROS 2 "
            "bag (RUN_DIR/rosbag2/) or a Rerun recording (RUN_DIR/run.rrd); topics in "
            "docs/export.md."
        ),
    )
    export.add_argument("run_dir", help="a run directory (coexistence run --out DIR)")
    export.add_argument("--format", required=True, choices=FORMATS, help="the file format")
    export.add_argument("--out", default=None, help="output path (default: inside RUN_DIR)")
    export.add_argument("--scenario", default=None, help=SCENARIO_HELP)
    export.set_defaults(func=_cmd_export)
    page = sub.add_parser(
        "view",
        help="write the replay page of a run (or the index of a campaign)",
        description=(
            "Write DIR/replay.html, a self-contained page replaying the run (open it at a time "
            "with #t=SECONDS); for a campaign directory (episodes.jsonl), a replay page per kept "
            "episode and DIR/index.html. --serve serves DIR on 127.0.0.1 until Ctrl-C."
        ),
    )
    page.add_argument("dir", help="a run directory, or a campaign directory")
    page.add_argument("--scenario", default=None, help=SCENARIO_HELP)
    page.add_argument("--serve", action="store_true", help="serve DIR on 127.0.0.1 afterwards")
    page.add_argument("--port", type=int, default=8000, help="port for --serve (0: any free)")
    page.add_argument(
        "--timeout", type=float, default=None, help="stop serving after this many seconds"
    )
    page.set_defaults(func=_cmd_view)


def add_run_option(run: argparse.ArgumentParser) -> None:
    """Add ``--export FORMAT`` (repeatable) to the ``run`` subcommand."""
    run.add_argument(
        "--export",
        action="append",
        choices=FORMATS,
        default=None,
        help="also export the run to this format (repeatable): files inside --out",
    )


def after_run(args: argparse.Namespace, code: int) -> int:
    """Export the finished run of ``args`` to each ``--export`` format; returns ``code``."""
    if not args.export:
        return code
    from coexistence.sim.scenario import resolve_scenario_path

    scenario = resolve_scenario_path(args.scenario)
    for fmt in args.export:
        print(f"  wrote {export_run(args.out, fmt, scenario_file=scenario)}")
    return code
