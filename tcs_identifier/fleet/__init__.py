# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Batches and fleets: many recordings identified as one job, and the view across a fleet.

- :mod:`.task`: one input (a bag or a CSV) identified as ``tcs-identify --json`` does, as
  one JSON Lines record with its ``source``; never raises.
- :mod:`.pool`: the tasks run in this process, on a local process pool or on a Dask
  distributed cluster, the outcomes in input order.
- :mod:`.summary`: the fleet table of such records: per source the physical parameters,
  their standard deviations and trust, outliers across the fleet (median/MAD rule).
- :mod:`.page`: the fleet summary written as ``index.html``, ``fleet.csv`` and figures.
- :mod:`.loopback`: a Dask cluster of real processes on 127.0.0.1 (tests, benchmarks).

docs/fleet.md describes the commands (``tcs-identify DATA...``, ``tcs-report --fleet``).
"""
