# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
A recording read for a model: its stamps and the model's signals, one call for every reader.

identifier_node derives a model's ``auto`` values (:mod:`tcs_identifier.core.derive`) from a
recording of the robot (``derive_from``): a CSV (columns named as the model's signals, or
as ``signal_map`` names them), a bag of one JointState topic (names through
``signal_map``) or, when the node reads several topics (``source.*``), a bag of them,
aligned as live.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from .dispatch import read_data
from .errors import DataError
from .multisource import from_parameters, read_sources


def read_for_model(path: str | os.PathLike[str], signals: Sequence[str],
                   params: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """
    Return (t [s], values (N, len(signals))) of a recording, finite rows only.

    ``params`` are identifier_node's flat parameters (``signal_map.<s>``, ``source.*``,
    ``align.*``).  DataError (one line) when the file cannot give the signals.
    """
    multi = from_parameters(params, signals)
    if multi is not None and Path(path).is_dir():     # a bag of the node's topics
        ns, values, _ = read_sources(path, multi)
        t = ns / 1e9
    else:
        stream = read_data(path)
        mapping = {s: str(params.get('signal_map.' + s) or s) for s in signals}
        values = stream.columns(list(signals), mapping)
        t = np.asarray(stream.t, dtype=float)
    good = np.all(np.isfinite(values), axis=1)
    if not good.any():
        raise DataError('%s: no sample with every signal finite (%s)'
                        % (path, ', '.join(signals)))
    return t[good], values[good]
