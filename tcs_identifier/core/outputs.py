# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The output registry: what the identifier publishes, records and writes, declared once.

Each :class:`Output` names one per-sample output of an
:class:`~tcs_identifier.core.identifier.Identifier`: its topic (a sensor_msgs/JointState
stamped like the sample it was computed from), its names, its value now (live) and its
rows in a :class:`~tcs_identifier.core.identifier.History` (offline), and its column
prefix in the ``tcs-identify --out-csv`` history.  identifier_node publishes every entry
whose node parameter ``publish.<topic>`` is true, the recorder records every entry's
topic, result bags (``tcs-identify --out-bag``) and the CSV history carry every entry.
Adding an output is one entry of :data:`OUTPUTS` (plus its docs).  No rclpy.
"""

from dataclasses import dataclass
from typing import Callable, Dict, Sequence, Tuple, TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # no import of the numerics: the recorder reads this registry too
    from .identifier import History, Identifier

__all__ = ['OUTPUTS', 'Output', 'by_topic', 'history_columns']


@dataclass(frozen=True)
class Output:
    """
    One per-sample output (module docstring).

    ``topic`` is relative (identifier_node's namespace applies); ``publish`` is the
    default of identifier_node's ``publish.<topic>`` parameter (an output that costs
    a publish per sample and is rarely watched may default to False).
    """

    topic: str
    prefix: str
    description: str
    names: Callable[['Identifier'], Sequence[str]]
    now: Callable[['Identifier'], np.ndarray]
    rows: Callable[['Identifier', 'History'], np.ndarray]
    publish: bool = True


OUTPUTS: Tuple[Output, ...] = (
    Output('estimates', 'est_', 'model parameter estimates thetahat (eqs 36-37)',
           lambda i: i.parameter_names, lambda i: i.estimates, lambda i, h: h.theta),
    Output('parameters', 'par_', 'physical parameters computed from the estimates '
           "(the model's parameters block; NaN where undefined)",
           lambda i: i.physical_names, lambda i: i.physical(), lambda i, h: i.physical(h.theta)),
    Output('prediction_errors', 'err_', 'prediction errors e_o = zhat_o - z_o, one per '
           'model equation (eq 36)', lambda i: i.output_names, lambda i: i.errors,
           lambda i, h: h.errors),
    Output('model_outputs', 'zhat_', 'model outputs zhat_o of the observer, one per model '
           'equation (eq 36)', lambda i: i.output_names, lambda i: i.zhat,
           lambda i, h: h.zhat, publish=False),
)


def by_topic() -> Dict[str, Output]:
    """Return the outputs by topic."""
    return {o.topic: o for o in OUTPUTS}


def history_columns(ident: 'Identifier',
                    hist: 'History') -> Tuple[Tuple[str, ...], np.ndarray]:
    """Return the CSV history's column names (prefix + name) and values of every output."""
    names = tuple(o.prefix + n for o in OUTPUTS for n in o.names(ident))
    values = np.hstack([np.asarray(o.rows(ident, hist), dtype=np.float64).reshape(
        hist.t.shape[0], -1) for o in OUTPUTS])
    return names, values
