"""The ``coexistence`` command line.

- ``coexistence run SCENARIO --out DIR``: run a scenario file (or a shipped scenario by name),
  write ``metrics.json``, ``trajectory.npz`` and plots into DIR.
- ``coexistence scenarios``: list the shipped scenarios, one line each.
- ``coexistence schema [SECTION]``: the documented schema of the scenario files.
- ``coexistence demo --out DIR``: run the main demo.
- ``coexistence bench NAME [--json]``: run a shipped benchmark (``benchmarks/``).

Exit codes: 0 success, 1 an expectation of the scenario failed, 2 bad input (a bad scenario
file, option or output folder: one message naming the file, the key and what was expected,
given before anything runs), 130 interrupted (Ctrl-C), 141 stdout closed by its reader
(``coexistence ... | head``: ends quietly).
"""

from __future__ import annotations

import os

# Single-threaded BLAS for this process and its children (multi-threaded BLAS spins on shared
# cores and slows the 100 Hz loops): the environment for every BLAS not loaded yet (scipy's,
# child processes); numpy's, already loaded by ``coexistence.errors``: _apply_blas_threads.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import argparse
import ast
import importlib.util
import json
import math
import shutil
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from coexistence.campaigns import command as campaign_command
from coexistence.data import data_dir
from coexistence.errors import CoexistenceError, ParameterError, UnknownChoiceError
from coexistence.export import commands as export_commands


def _apply_blas_threads() -> None:
    """Set numpy's bundled OpenBLAS, loaded before the environment above was set, to
    OPENBLAS_NUM_THREADS through its own call (nothing for another BLAS)."""
    import ctypes
    import glob

    import numpy

    libs = os.path.join(os.path.dirname(numpy.__file__), os.pardir, "numpy.libs")
    for path in glob.glob(os.path.join(libs, "lib*openblas*.so*")):
        for symbol in ("scipy_openblas_set_num_threads64_", "openblas_set_num_threads64_"):
            try:
                getattr(ctypes.CDLL(path), symbol)(int(os.environ["OPENBLAS_NUM_THREADS"]))
                return
            except (OSError, AttributeError, ValueError):
                continue


_apply_blas_threads()

#: The benchmark scripts shipped with the package (top-level ``benchmarks`` in a checkout).
BENCHMARK_DIR = data_dir("benchmarks")
#: The scenario ``coexistence demo`` runs for each model.
DEMO_SCENARIOS = {"fullbody": "framework_demo", "lipm": "framework_demo_lipm"}
#: Longest simulated time (s) ``coexistence run`` accepts without ``--force``, for ``--duration``
#: and for the scenario file's own ``scenario.duration``: ten minutes of simulated time, about
#: two hours of wall time for a full-body run with video.
MAX_DURATION = 600.0
#: The kinds of file a run writes into its ``--out`` folder; an earlier run's files of these
#: kinds are removed before a new run (the folder never mixes two runs).
OUTPUT_SUFFIXES = (".json", ".npz", ".png", ".mp4", ".mcap", ".rrd", ".html")
#: Folders a run writes (``run --export rosbag2``), removed like the files.
OUTPUT_FOLDERS = ("rosbag2",)
#: The file that marks a folder as the output of an earlier run.
RUN_MARKER = "metrics.json"
#: Exit code of a run interrupted with Ctrl-C (128 + SIGINT).
EXIT_INTERRUPTED = 130
#: Exit code when stdout's reader went away (``coexistence ... | head``): 128 + SIGPIPE, what a
#: program killed by the signal returns; nothing is printed.
EXIT_BROKEN_PIPE = 141

RUN_EPILOG = f"""\
outputs (in --out):
  metrics.json    the run's metrics and the verdict on each [[expect]] of the file
  trajectory.npz  time series: t, com, com_vel, zmp, zmp_margin, footsteps, ...
  *.png           plots (top_view, com_zmp, timeline, evasion_*, pursuit_evasion)
  video.mp4, snapshots.png   with --video (full-body scenarios)
  run.mcap, rosbag2/, run.rrd  with --export

an existing --out folder:
  empty: used; the output folder of an earlier run (it holds {RUN_MARKER}): that run's
  {", ".join("*" + s for s in OUTPUT_SUFFIXES)} files and {", ".join(OUTPUT_FOLDERS)}/ are
  removed first, other files are kept;
  any other non-empty folder: refused (exit 2), so a folder never mixes two runs.

exit codes:
  0    the run ended and every expectation passed
  1    an expectation failed
  2    bad input: scenario file, option or output folder (checked before the run starts;
       nothing is written)
  130  interrupted (Ctrl-C)
  141  stdout closed by its reader (e.g. `| head`), ends quietly

--duration and the file's duration are limited to {MAX_DURATION:g} s of simulated time
unless --force.
"""


class PlainProgress:
    """Progress as plain lines on a stream that is not a terminal (a log): one line every
    ``step`` of the run (fraction), with the elapsed wall time and an ETA."""

    def __init__(self, description: str, stream: Any, step: float = 0.1) -> None:
        self.description = description
        self.stream = stream
        self.step = step
        self._start = time.perf_counter()
        self._next = 0.0

    def __call__(self, fraction: float) -> None:
        fraction = min(1.0, max(0.0, fraction))
        if fraction < self._next:
            return
        elapsed = time.perf_counter() - self._start
        eta = elapsed * (1.0 - fraction) / fraction if fraction > 0.0 else math.nan
        eta_text = f"{eta:.0f} s" if math.isfinite(eta) else "?"
        print(
            f"{self.description}: {100 * fraction:3.0f}% elapsed {elapsed:.0f} s, ETA {eta_text}",
            file=self.stream,
            flush=True,
        )
        self._next = (math.floor(fraction / self.step) + 1) * self.step

    def close(self) -> None:
        pass


def _progress_bar(quiet: bool, description: str) -> tuple[Any, Any]:
    """A callback showing the progress on stderr, and the object to close (both None when
    quiet): a tqdm bar with an ETA on a terminal, :class:`PlainProgress` lines otherwise."""
    if quiet:
        return None, None
    if not sys.stderr.isatty():
        plain = PlainProgress(description, sys.stderr)
        return plain, plain
    from tqdm import tqdm

    bar = tqdm(
        total=100,
        desc=description,
        unit="%",
        leave=False,
        file=sys.stderr,
        bar_format="{desc}: {percentage:3.0f}%|{bar}| {elapsed}, ETA {remaining}",
    )

    def update(fraction: float) -> None:
        bar.n = round(100 * min(1.0, fraction))
        bar.refresh()

    return update, bar


def check_duration(duration: float | None, *, force: bool, what: str = "--duration") -> None:
    """Refuse a simulated time that is not finite and > 0, or above :data:`MAX_DURATION`
    without ``force``; ``what`` names the option or key in the message."""
    if duration is None:
        return
    if not math.isfinite(duration) or duration <= 0.0:
        raise ParameterError(f"{what}: expected a finite number of seconds > 0, got {duration}")
    if duration > MAX_DURATION and not force:
        raise ParameterError(
            f"{what}: expected at most {MAX_DURATION:g} s of simulated time (the maximum; "
            f"--force runs longer), got {duration:g} s"
        )


def prepare_out(out: Path) -> None:
    """Make ``out`` ready for a run before it starts (see ``coexistence run --help``): refuse a
    file, a path under a file, a folder that cannot be written and a non-empty folder that is
    not an earlier run's; create the folder; remove an earlier run's outputs."""
    if out.exists() and not out.is_dir():
        raise ParameterError(f"--out {out}: is a file; expected a folder (existing or new)")
    ancestor = out
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise ParameterError(f"--out {out}: lies under the file {ancestor}; expected a folder")
    if out.is_dir():
        entries = list(out.iterdir())
        if entries and not (out / RUN_MARKER).is_file():
            raise ParameterError(
                f"--out {out}: the folder is not empty and is not the output folder of an "
                f"earlier run (no {RUN_MARKER}); expected a new, an empty or an earlier run's "
                f"folder"
            )
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out):
            pass
    except OSError as error:
        raise ParameterError(
            f"--out {out}: cannot write there ({error.strerror}); expected a writable folder"
        ) from error
    for entry in out.iterdir():
        if entry.is_file() and entry.suffix in OUTPUT_SUFFIXES:
            entry.unlink()
        elif entry.is_dir() and entry.name in OUTPUT_FOLDERS:
            shutil.rmtree(entry)


def _load_checked(scenario_arg: str, duration: float | None, force: bool) -> Path:
    """The scenario file of ``scenario_arg``, loaded and validated (with ``duration``) so that
    every error of the file or the options shows before anything runs."""
    from coexistence.safety import SupervisorScript
    from coexistence.sim.scenario import load_scenario_file, resolve_scenario_path, with_duration

    check_duration(duration, force=force)
    path = resolve_scenario_path(scenario_arg)
    loaded = load_scenario_file(path)
    if duration is not None:
        loaded = with_duration(loaded, duration)
    own = loaded.duration if isinstance(loaded, SupervisorScript) else loaded.scenario.duration
    check_duration(own, force=force, what=f"{path}: [scenario.duration]")
    return path


def _run_one(
    scenario_arg: str,
    out: Path,
    quiet: bool,
    video: bool = False,
    duration: float | None = None,
    force: bool = False,
) -> int:
    from coexistence.sim.run_file import run_scenario_file

    path = _load_checked(scenario_arg, duration, force)
    prepare_out(out)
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
    code = _run_one(
        args.scenario, Path(args.out), args.quiet, args.video, args.duration, args.force
    )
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


def _benchmark_listing() -> str:
    """One line per shipped benchmark: its name and the first line of its docstring."""
    lines = ["benchmarks:"]
    for name in _benchmark_names():
        path = BENCHMARK_DIR / f"bench_{name}.py"
        doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""
        lines.append(f"  {name:16s} {doc.splitlines()[0] if doc else ''}")
    return "\n".join(lines)


def _module_example(module_doc: str, table: str) -> str:
    """The commented example of ``[table]`` (or ``[[table]]``) in a module docstring's schema
    block: from its header line to the next table header or the end of the block."""
    block: list[str] = []
    for line in module_doc.splitlines():
        stripped = line.strip()
        is_header = stripped.startswith("[") and not stripped.startswith("[0")
        if block:
            if (is_header and line.startswith(" ")) or (line and not line.startswith(" ")):
                break
            block.append(line)
        elif line.startswith(" ") and stripped.split("#")[0].strip() in (
            f"[{table}]",
            f"[[{table}]]",
        ):
            block.append(line)
    while block and not block[-1].strip():
        block.pop()
    return "\n".join(block)


def _schema_sections() -> dict[str, tuple[str, type | None, str]]:
    """Every table of a scenario file: name -> (header as written in TOML, the dataclass that
    is its schema or None, its documentation)."""
    import dataclasses
    import inspect
    import types
    import typing

    import coexistence.safety.script as script_module
    from coexistence.sim.scenario import Scenario

    sections: dict[str, tuple[str, type | None, str]] = {}
    hints = typing.get_type_hints(Scenario)
    for f in dataclasses.fields(Scenario):
        if not f.init or not f.metadata.get("toml", True):
            continue
        annotation, header = hints[f.name], f"[{f.name}]"
        if typing.get_origin(annotation) in (typing.Union, types.UnionType):
            annotation = next(a for a in typing.get_args(annotation) if a is not type(None))
        if typing.get_origin(annotation) is tuple:
            annotation, header = typing.get_args(annotation)[0], f"[[{f.name}]]"
        if dataclasses.is_dataclass(annotation) and isinstance(annotation, type):
            doc = inspect.getdoc(annotation) or ""
            example = _module_example(inspect.getdoc(inspect.getmodule(annotation)) or "", f.name)
            sections[f.name] = (header, annotation, f"{doc}\n\n{example}" if example else doc)
    sections["script"] = ("[script]", None, inspect.getdoc(script_module) or "")
    return sections


def _cmd_schema(args: argparse.Namespace) -> int:
    from coexistence.sim.schema import schema_lines

    sections = _schema_sections()
    names = [args.section] if args.section else list(sections)
    for name in names:
        if name not in sections:
            raise UnknownChoiceError("schema section", name, sections)
    for i, name in enumerate(names):
        header, cls, doc = sections[name]
        if i:
            print()
        print(header)
        if cls is not None:
            for line in schema_lines(cls):
                print(f"  {line}")
        if cls is None and not args.section:
            print(f"  (a supervisor input script: `coexistence schema {name}`)")
        elif doc and args.section:
            print()
            print("\n".join(f"  {line}" if line else "" for line in doc.splitlines()))
    if not args.section:
        print("\n`coexistence schema SECTION` adds the section's documentation.")
    return 0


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
    options: list[str] = getattr(args, "options", [])
    if options:  # the benchmark's own options: its command line
        main = getattr(module, "main", None)
        if main is None:
            raise ParameterError(f"benchmark {args.name} takes no options, got {options}")
        saved = sys.argv
        sys.argv = [str(path), *options, *(["--json"] if args.json else [])]
        try:
            main()
        finally:
            sys.argv = saved
        return 0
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
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser(
        "run",
        help="run a scenario and write its outputs",
        description="Run a scenario file, or a shipped scenario by name, and write its outputs.",
        epilog=RUN_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    run.add_argument("scenario", help="a scenario file, or the name of a shipped scenario")
    run.add_argument(
        "--out", required=True, help="output folder (created; see below for an existing one)"
    )
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.add_argument(
        "--video",
        action="store_true",
        help="render an MP4 and a snapshot strip (full-body scenarios; MUJOCO_GL=egl or osmesa)",
    )
    run.add_argument(
        "--duration",
        type=float,
        default=None,
        help=f"simulated time (s) instead of the scenario's, > 0, at most {MAX_DURATION:g}",
    )
    run.add_argument(
        "--force", action="store_true", help=f"allow more than {MAX_DURATION:g} s of simulated time"
    )
    export_commands.add_run_option(run)
    run.set_defaults(func=_cmd_run)
    schema = sub.add_parser(
        "schema",
        help="print the documented schema of the scenario files",
        description="The tables of a scenario file, their keys, types and defaults; with "
        "SECTION, also the section's documentation.",
    )
    schema.add_argument("section", nargs="?", help="a table name, e.g. evasion or humans")
    schema.set_defaults(func=_cmd_schema)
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
    bench = sub.add_parser(
        "bench",
        help="run a shipped benchmark (benchmarks/)",
        description="Run a shipped benchmark and print its figures (medians, p99, max, ratios). "
        "Its own options follow a --, e.g. coexistence bench fullbody_walk --json -- "
        "--replan-every 1 (the script's --help lists them).",
        epilog=_benchmark_listing(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    bench.add_argument("name", help="benchmark name (listed below), e.g. closed_form")
    bench.add_argument("--json", action="store_true", help="print a JSON object")
    bench.set_defaults(func=_cmd_bench)
    campaign_command.add_parser(sub)
    export_commands.add_parsers(sub)
    return parser


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("coexistence")
    except PackageNotFoundError:  # run from a source tree that is not installed
        from coexistence import __version__

        return __version__


def _quiet_broken_pipe() -> int:
    """Stdout was closed by its reader (``coexistence ... | head``): end quietly, without the
    interpreter's "Exception ignored" message when it flushes stdout at exit."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    os.close(devnull)
    return EXIT_BROKEN_PIPE


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code (see the module docstring)."""
    try:
        words = list(sys.argv[1:] if argv is None else argv)
        options: list[str] = []
        if words[:1] == ["bench"] and "--" in words:  # the benchmark's own options
            cut = words.index("--")
            words, options = words[:cut], words[cut + 1 :]
        args = build_parser().parse_args(words)
        if args.command == "bench":
            args.options = options
        code = int(args.func(args))
        sys.stdout.flush()
        return code
    except CoexistenceError as error:
        print(f"coexistence: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("coexistence: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        return _quiet_broken_pipe()


if __name__ == "__main__":
    raise SystemExit(main())
