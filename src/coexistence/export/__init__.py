"""Runs exported to the tools robotics people use, and a replay page for the browser.

- :mod:`~coexistence.export.run_data`: a run directory read into typed values;
- :mod:`~coexistence.export.derived`: capture point, support feet and base pose per sample;
- :mod:`~coexistence.export.mcap_writer`: MCAP with Foxglove schemas (and a Foxglove layout);
- :mod:`~coexistence.export.rosbag2_writer`: a ROS 2 bag of standard messages (``rosbags``);
- :mod:`~coexistence.export.rerun_writer`: a Rerun recording (``.rrd``, optional extra);
- :mod:`~coexistence.export.replay_page`: the self-contained ``replay.html``;
- :mod:`~coexistence.export.campaign_index`: the index page of a campaign;
- :mod:`~coexistence.export.commands`: the ``export`` and ``view`` subcommands.
"""
