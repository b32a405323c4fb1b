# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Pictures of an identification run: the paper's figures for any run (``tcs-report``).

:mod:`.figures` holds the plotting functions (plain arrays in, matplotlib figures out,
usable from a notebook), :mod:`.collect` gathers what they show from a run (samples
identified here, or a result history), :mod:`.compose` decides which figures a run gets
and writes them, :mod:`.page` writes ``index.html``.  See docs/report.md.
"""
