"""``coexistence campaign CAMPAIGN --out DIR [--workers N] [--executor local|ray]
[--address ADDR] [--resume] [--quiet]``: run a campaign file (or a shipped campaign by name)
and print its table. Exit code 0 when every episode passed, 1 when one failed or crashed, 2
for a bad campaign or scenario file (from the CLI's error handler)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any


def _cmd_campaign(args: argparse.Namespace) -> int:
    from coexistence.campaigns.campaign_file import load_campaign
    from coexistence.campaigns.runner import make_executor, run_campaign
    from coexistence.campaigns.shipped import resolve_campaign_path

    campaign = load_campaign(resolve_campaign_path(args.campaign))
    executor = make_executor(args.executor, args.workers, args.address)
    result = run_campaign(
        campaign, Path(args.out), executor=executor, resume=args.resume, progress=not args.quiet
    )
    print(result.summary.table())
    failed = result.summary.passed.k < result.summary.n_episodes
    extra = ", failures/" if failed else ""
    print(f"  wrote {args.out}/: episodes.jsonl, episodes.parquet, summary.json, plots/{extra}")
    if result.summary.passed.k < result.summary.n_episodes:
        print(
            f"coexistence: campaign {campaign.name}: "
            f"{result.summary.n_episodes - result.summary.passed.k} episode(s) failed; replay "
            f"files in {args.out}/failures/",
            file=sys.stderr,
        )
        return 1
    return 0


def add_parser(sub: Any) -> argparse.ArgumentParser:
    """Add the ``campaign`` subcommand to the CLI's subparsers."""
    p = sub.add_parser("campaign", help="run a campaign: a sweep or Monte Carlo over a scenario")
    p.add_argument("campaign", help="a campaign file, or the name of a shipped campaign")
    p.add_argument("--out", required=True, help="output folder (created)")
    p.add_argument("--workers", type=int, default=None, help="parallel episodes (default: cores)")
    p.add_argument(
        "--executor",
        choices=("local", "ray"),
        default="local",
        help="local process pool (default) or Ray",
    )
    p.add_argument(
        "--address",
        default=None,
        help="Ray cluster address (auto, ray://head:10001); a local Ray if absent",
    )
    p.add_argument("--resume", action="store_true", help="skip the episodes already finished")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=_cmd_campaign)
    return p
