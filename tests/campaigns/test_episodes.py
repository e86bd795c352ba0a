"""Episode expansion and seeding."""

import itertools

import numpy as np

from coexistence.campaigns.campaign_file import load_campaign
from coexistence.campaigns.episodes import build_episode, episode_seed, expand

from .conftest import write_campaign


def test_seeds_depend_only_on_campaign_seed_and_index(tiny):
    c = load_campaign(tiny)
    a, b = expand(c), expand(c)
    assert [e.seed for e in a] == [e.seed for e in b]
    assert a[1].seed == episode_seed(7, 1)
    assert len({e.seed for e in a}) == len(a)
    assert build_episode(c, 1) == a[1]  # built alone, the same


def test_params_are_written_into_the_table(tiny):
    c = load_campaign(tiny)
    for e in expand(c):
        assert e.table["emergency_stop"]["time"] == e.params["stop_time"]
        assert e.table["commands"][0]["vx"] == e.params["vx"]
        assert 0.1 <= e.params["vx"] < 0.2
        assert e.params["vx_cm"] == round(100 * e.params["vx"], 3)
        assert e.table["scenario"]["duration"] == 3.0
        # the draw is the first uniform of the episode's own generator
        rng = np.random.default_rng(e.seed)
        assert e.params["vx"] == rng.uniform(0.1, 0.2)
    assert c.base_table["scenario"]["duration"] != 3.0  # the base is not modified


def test_grid_product_order_and_repeats(tmp_path):
    extra = '\n[[grid]]\nname = "k"\nkey = "ismpc.k_x"\nvalues = [1.0, 2.0, 3.0]\n'
    path = write_campaign(tmp_path, extra=extra)
    path.write_text(path.read_text().replace("seed = 7", "seed = 7\nrepeats = 2"))
    c = load_campaign(path)
    assert c.n_episodes == 2 * 3 * 2
    cells = [(e.params["stop_time"], e.params["k"]) for e in expand(c)]
    expected = [cell for cell in itertools.product([1.5, 1.8], [1.0, 2.0, 3.0]) for _ in range(2)]
    assert cells == expected


def test_keep_first_truncates_people():
    from coexistence.campaigns.shipped import resolve_campaign_path

    c = load_campaign(resolve_campaign_path("encounters"))
    counts = {
        len(e.table.get("humans", []))
        for e in (build_episode(c, i) for i in range(0, c.n_episodes, 7))
    }
    assert counts <= {1, 2, 3} and len(counts) > 1
