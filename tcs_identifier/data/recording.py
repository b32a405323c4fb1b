# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
A recording read for a model: its stamps and the model's signals, one call for every reader.

identifier_node derives a model's ``auto`` values (:mod:`tcs_identifier.core.derive`) from a
recording of the robot (``derive_from``): a CSV, a bag of one JointState topic (names
through ``signal_map``) or a bag of several topics (the node's ``source.*`` parameters,
aligned as live).  ``tcs-identify`` reads its data the same way.
"""

from __future__ import annotations

import os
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
    if multi is not None:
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
