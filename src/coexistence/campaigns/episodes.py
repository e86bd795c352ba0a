"""Episode expansion: every episode of a campaign, with its seed, parameters and scenario.

Episode ``i`` (0-based) is grid cell ``i // repeats`` (cells in the Cartesian product of the
grids, the last grid varying fastest) and its seed is drawn from
``numpy.random.SeedSequence([campaign.seed, i])``, so it depends only on the campaign seed
and the index: the same on any executor, in any order, on resume. The episode's random draws
come from a generator seeded with it.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

import numpy as np

from coexistence.campaigns.campaign_file import Campaign
from coexistence.campaigns.dotted import get_path, set_path
from coexistence.errors import CoexistenceError, ScenarioError
from coexistence.sim.scenario import parse_scenario


@dataclass(frozen=True)
class Episode:
    """One episode: ``index``, ``seed`` (uint32), ``params`` (parameter name -> value, JSON
    types) and ``table``, the overridden scenario as a raw TOML table."""

    index: int
    seed: int
    params: dict[str, Any]
    table: dict[str, Any]


def episode_seed(campaign_seed: int, index: int) -> int:
    """The seed of episode ``index``: a uint32 from SeedSequence([campaign_seed, index])."""
    return int(np.random.SeedSequence([campaign_seed, index]).generate_state(1)[0])


def _plain(value: Any) -> Any:
    """A TOML/JSON-plain copy of a value (numpy scalars to Python)."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


def build_episode(campaign: Campaign, index: int) -> Episode:
    """Episode ``index`` of ``campaign`` (0 <= index < n_episodes), validated as a scenario."""
    if not 0 <= index < campaign.n_episodes:
        raise ValueError(f"episode index {index} outside 0..{campaign.n_episodes - 1}")
    shape = tuple(len(a.values) for a in campaign.grid)
    cell = (
        tuple(int(j) for j in np.unravel_index(index // campaign.repeats, shape)) if shape else ()
    )
    seed = episode_seed(campaign.seed, index)
    rng = np.random.default_rng(seed)
    table = copy.deepcopy(campaign.base_table)
    params: dict[str, Any] = {}
    truncations: list[tuple[str, int]] = []
    for key, value in campaign.overrides:
        set_path(table, key, _plain(value))
    for axis, j in zip(campaign.grid, cell, strict=True):
        value = _plain(axis.values[j])
        params[axis.name] = value
        if axis.key is not None:
            if axis.keep_first:
                truncations.append((axis.key, int(value)))
            else:
                set_path(table, axis.key, value)
    for draw in campaign.random:
        value = _plain(draw.distribution.draw(rng))
        params[draw.name] = value
        if draw.key is not None:
            set_path(table, draw.key, value)
    where = f"{campaign.source} episode {index}"
    for i, derived in enumerate(campaign.derived):
        try:
            value = _plain(derived.value(params))
        except CoexistenceError as error:
            raise ScenarioError(
                str(campaign.source), f"derived.{i}.value", f"{where}: {error}"
            ) from error
        params[derived.name] = value
        if derived.key is not None:
            set_path(table, derived.key, value)
    if campaign.seed_key is not None:
        set_path(table, campaign.seed_key, seed)
    for key, n in truncations:
        del get_path(table, key)[n:]
        if not get_path(table, key):  # an empty array of tables is the absent key
            parent, _, last = key.rpartition(".")
            container = get_path(table, parent) if parent else table
            del container[last]
    try:
        parse_scenario(table, source=where)
    except ScenarioError as error:
        raise ScenarioError(
            str(campaign.source), error.key, f"{where} is not a valid scenario: {error}"
        ) from error
    return Episode(index, seed, params, table)


def expand(campaign: Campaign) -> list[Episode]:
    """Every episode of the campaign, in index order (each validated as a scenario)."""
    return [build_episode(campaign, i) for i in range(campaign.n_episodes)]
