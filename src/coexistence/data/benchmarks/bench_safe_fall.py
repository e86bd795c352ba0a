"""Impact of provoked falls with and without the safe fall (thesis sec. 6.1) on the MuJoCo
full body: the standing robot pushed in 8 directions (NAO 0.6 m/s, JVRC-1 0.5 m/s of CoM
velocity, each a fall), then the four axis directions again with a person 20 deg off the push
direction (:func:`coexistence.sim.fall_study.impact_pushes`). Without the behavior the
standing controller commands until the fall is detected and the last set points are held; with
it the fall controller takes over at r_fall > r_fall_high (crouch, arms, compliance, the fall
direction bent away from the person).

Per push: the speed (m/s) of the head and torso bodies at their first floor impact ("-": never
touched the floor), the planned and achieved fall direction, the person's clearance. Keys of
:func:`run_benchmark`: ``<robot>_<body>_<median|mean>_<without|with>_m_s`` (a body that never
touched counts as 0), ``..._touched_median_...`` (over the falls where it touched),
``<robot>_<body>_ratio`` (of the means, with / without), impacts, person contacts, the mean
direction error (:func:`~coexistence.sim.fall_study.compare_impacts`). ``--out`` writes
every trial (JSON).
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

from coexistence.sim.fall_study import (
    ImpactOutcome,
    compare_impacts,
    impact_pushes,
    impact_study,
)

ROBOTS = ("nao", "jvrc1")


def _speed(outcome: ImpactOutcome, body: str) -> str:
    b = getattr(outcome, body)
    return "   -" if b is None else f"{b.speed:4.2f}"


def print_table(name: str, without: list[ImpactOutcome], with_: list[ImpactOutcome]) -> None:
    """One line per push: head/torso impact speed without -> with, directions, person."""
    print(
        f"{name}: push (deg, m/s, person) | head m/s without -> with | torso | "
        "plan: kind natural -> chosen, achieved (deg) | person min distance without / with (m)"
    )
    for a, b in zip(without, with_, strict=True):
        t = a.trial
        person = "" if t.person_offset_deg is None else f"+{t.person_offset_deg:g}"
        plan = b.plan
        planned = "" if plan is None else (
            f"{plan.kind.value:8s} {math.degrees(plan.natural_direction):5.0f} -> "
            f"{math.degrees(plan.direction):5.0f}"
        )  # fmt: skip
        achieved = (
            "" if b.achieved_direction is None else f"{math.degrees(b.achieved_direction):5.0f}"
        )
        dist = ""
        if a.person_min_distance is not None and b.person_min_distance is not None:
            dist = f"{a.person_min_distance:6.3f} / {b.person_min_distance:6.3f}"
        print(f"  {t.direction_deg:5.0f} {t.speed:4.2f} {person:4s} | {_speed(a, 'head')} -> "
              f"{_speed(b, 'head')} | {_speed(a, 'torso')} -> {_speed(b, 'torso')} | {planned} "
              f"{achieved} | {dist}")  # fmt: skip


def run_benchmark(
    robots: tuple[str, ...] = ROBOTS, out: str | Path | None = None, *, table: bool = False
) -> dict[str, float]:
    """Every robot's impact study with and without the behavior (module docstring); writes
    the trials to ``out`` (JSON) if given, prints the per-push table if ``table``."""
    results: dict[str, float] = {}
    trials: dict[str, object] = {}
    for name in robots:
        started = time.perf_counter()
        pushes = impact_pushes(name)
        without = impact_study(name, pushes, with_behavior=False)
        with_ = impact_study(name, pushes, with_behavior=True)
        if table:
            print_table(name, without, with_)
        for key, value in compare_impacts(without, with_).items():
            results[f"{name}_{key}"] = value
        results[f"{name}_wall_s"] = time.perf_counter() - started
        trials[name] = {
            "without": [o.summary() for o in without],
            "with": [o.summary() for o in with_],
        }
    if out is not None:
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        Path(out).write_text(json.dumps({"summary": results, "trials": trials}, indent=2))
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--robots", nargs="+", choices=ROBOTS, default=list(ROBOTS))
    parser.add_argument("--out", type=Path, help="write every trial to this JSON file")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    args = parser.parse_args()
    results = run_benchmark(tuple(args.robots), args.out, table=not args.json)
    if args.json:
        print(json.dumps(results, indent=2))
        return
    for name in args.robots:
        n = results[f"{name}_trials"]
        print(f"{name}: impact speed (m/s) over {n:.0f} falls, without -> with the safe fall "
              "(median and mean with 0 for a body that never touched the floor; median of "
              "those that touched)")  # fmt: skip
        for body in ("head", "torso"):
            r = {k: results[f"{name}_{body}_{k}"] for k in
                 ("median_without_m_s", "median_with_m_s", "mean_without_m_s",
                  "mean_with_m_s", "touched_median_without_m_s", "touched_median_with_m_s",
                  "ratio", "impacts_without", "impacts_with")}  # fmt: skip
            print(f"  {body:5s} median {r['median_without_m_s']:.2f} -> {r['median_with_m_s']:.2f}"
                  f", mean {r['mean_without_m_s']:.2f} -> {r['mean_with_m_s']:.2f} (ratio "
                  f"{r['ratio']:.2f}), touched {r['impacts_without']:.0f} -> "
                  f"{r['impacts_with']:.0f} (median {r['touched_median_without_m_s']:.2f} -> "
                  f"{r['touched_median_with_m_s']:.2f})")  # fmt: skip
        print(f"  person contacts without {results[f'{name}_person_contacts_without']:.0f} / "
              f"with {results[f'{name}_person_contacts_with']:.0f} of "
              f"{results[f'{name}_person_trials_with']:.0f}; mean |achieved - planned| "
              f"direction {results[f'{name}_direction_error_mean_deg']:.0f} deg; "
              f"{results[f'{name}_wall_s']:.1f} s")  # fmt: skip


if __name__ == "__main__":
    main()
