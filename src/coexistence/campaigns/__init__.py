"""Safety campaigns: sweeps and Monte Carlo over scenarios.

The data flow is in the module names: ``campaign_file`` (schema, axes from ``axes``, scenario
keys by ``dotted`` path, ``expressions`` for derived values, ``verdicts``) -> ``episodes``
(expansion and seeding) -> ``episode_run`` (one episode, never raising) on an executor
(``local_executor``, ``ray_executor``) -> ``records`` (jsonl, Parquet) -> ``statistics``
(Wilson intervals, percentiles), ``plots``, ``failures`` (replay files); ``runner`` ties them
together, ``command`` is the CLI, ``shipped`` finds the shipped campaign files.

Nothing is imported here, so that the CLI starts fast: import the modules.
"""
