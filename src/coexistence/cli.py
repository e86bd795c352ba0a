"""The ``coexistence`` command line.

- ``coexistence run SCENARIO --out DIR``: run a scenario file (or a shipped scenario by name),
  write ``metrics.json``, ``trajectory.npz`` and plots into DIR.
- ``coexistence scenarios``: list the shipped scenarios, one line each.
- ``coexistence demo --out DIR``: run the main demo.
- ``coexistence bench NAME [--json]``: run a benchmark from ``benchmarks/``.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from coexistence.data import data_dir
from coexistence.errors import CoexistenceError, UnknownChoiceError
from coexistence.export import commands as export_commands

#: The benchmark scripts shipped with the package (top-level ``benchmarks`` in a checkout).
BENCHMARK_DIR = data_dir("benchmarks")
#: The scenario ``coexistence demo`` runs for each model.
DEMO_SCENARIOS = {"fullbody": "framework_demo", "lipm": "framework_demo_lipm"}


def _progress_bar(quiet: bool, description: str) -> tuple[Any, Any]:
    """A callback driving a tqdm bar on stderr, and the bar (both None when quiet)."""
    if quiet:
        return None, None
    from tqdm import tqdm

    bar = tqdm(
        total=100,
        desc=description,
        unit="%",
        leave=False,
        file=sys.stderr,
        bar_format="{desc}: {percentage:3.0f}%|{bar}| {elapsed}<{remaining}",
    )

    def update(fraction: float) -> None:
        bar.n = round(100 * min(1.0, fraction))
        bar.refresh()

    return update, bar


def _run_one(
    scenario_arg: str, out: Path, quiet: bool, video: bool = False, duration: float | None = None
) -> int:
    from coexistence.sim.run_file import run_scenario_file
    from coexistence.sim.scenario import resolve_scenario_path

    path = resolve_scenario_path(scenario_arg)
    update, bar = _progress_bar(quiet, path.stem)
    try:
        summary = run_scenario_file(path, out, progress=update, video=video, duration=duration)
    finally:
        if bar is not None:
            bar.close()
    for line in summary.lines:
        print(line)
    print(f"  wrote {', '.join(str(f) for f in summary.files)}")
    if not summary.passed:
        print(f"coexistence: {path.stem}: an expectation failed (see above)", file=sys.stderr)
        return 1
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    code = _run_one(args.scenario, Path(args.out), args.quiet, args.video, args.duration)
    return export_commands.after_run(args, code)


def _cmd_scenarios(args: argparse.Namespace) -> int:
    from coexistence.safety import SupervisorScript
    from coexistence.sim.scenario import load_scenario_file, shipped_scenarios

    for path in shipped_scenarios():
        loaded = load_scenario_file(path)
        if isinstance(loaded, SupervisorScript):
            print(
                f"{path.stem:32s} {'-':6s} {'script':8s} {loaded.duration:6.1f} s  "
                f"{loaded.description}"
            )
            continue
        s = loaded.scenario
        print(f"{path.stem:32s} {s.robot:6s} {s.model:8s} {s.duration:6.1f} s  {s.description}")
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    """The framework demo of thesis ch. 7.4 (Fig. 7.15): full body by default."""
    name = DEMO_SCENARIOS[args.model]
    code = _run_one(name, Path(args.out), args.quiet, video=args.model == "fullbody")
    print(f"demo results in {args.out}/")
    return code


def _benchmark_names() -> list[str]:
    return sorted(p.stem.removeprefix("bench_") for p in BENCHMARK_DIR.glob("bench_*.py"))


def _cmd_bench(args: argparse.Namespace) -> int:
    path = BENCHMARK_DIR / f"bench_{args.name}.py"
    if not path.exists():
        raise UnknownChoiceError("benchmark", args.name, _benchmark_names())
    if str(BENCHMARK_DIR) not in sys.path:
        sys.path.insert(0, str(BENCHMARK_DIR))  # for the shared benchmarks/timing.py
    spec = importlib.util.spec_from_file_location(f"bench_{args.name}", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    results = module.run_benchmark()
    if args.json:
        print(json.dumps(results, indent=2))
    else:
        for key, value in results.items():
            print(f"{key:40s} {value}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="coexistence",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a scenario and write its outputs")
    run.add_argument("scenario", help="a scenario file, or the name of a shipped scenario")
    run.add_argument("--out", required=True, help="output folder (created)")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.add_argument(
        "--video",
        action="store_true",
        help="render an MP4 and a snapshot strip (full-body scenarios; MUJOCO_GL=egl or osmesa)",
    )
    run.add_argument(
        "--duration", type=float, default=None, help="simulated time (s) instead of the scenario's"
    )
    export_commands.add_run_option(run)
    run.set_defaults(func=_cmd_run)
    scen = sub.add_parser("scenarios", help="list the shipped scenarios")
    scen.set_defaults(func=_cmd_scenarios)
    demo = sub.add_parser("demo", help="run the main demo")
    demo.add_argument("--out", default="results/demo", help="output folder (created)")
    demo.add_argument("--quiet", action="store_true", help="no progress bar")
    demo.add_argument(
        "--model",
        choices=sorted(DEMO_SCENARIOS),
        default="fullbody",
        help="full body in MuJoCo (default, with video) or the reduced model",
    )
    demo.set_defaults(func=_cmd_demo)
    bench = sub.add_parser("bench", help="run a benchmark from benchmarks/")
    bench.add_argument("name", help="benchmark name, e.g. closed_form")
    bench.add_argument("--json", action="store_true", help="print a JSON object")
    bench.set_defaults(func=_cmd_bench)
    export_commands.add_parsers(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except CoexistenceError as error:
        print(f"coexistence: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
