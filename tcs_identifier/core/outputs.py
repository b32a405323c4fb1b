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

Every value carries its trust (:func:`marks`): in a JointState ``velocity`` is its standard
deviation (NaN where the law keeps none) and ``effort`` 1.0 when the trust rule
(:mod:`.trust`, through :meth:`.guarded.Guard.verdict`) trusts it, 0.0 when not.  ``kind``
says what the values are: ``model`` (model parameters: their own verdict and std),
``physical`` (physical parameters: likewise) or ``equation`` (one value per model equation:
no std; trusted when every model parameter of the equation is).
"""

from dataclasses import dataclass
from typing import Callable, Dict, Sequence, Tuple, TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # no import of the numerics: the recorder reads this registry too
    from .identifier import History, Identifier
    from .trust import Trust

__all__ = ['KINDS', 'OUTPUTS', 'Output', 'by_topic', 'history_columns', 'marked_rows',
           'marks']

KINDS = ('model', 'physical', 'equation')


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
    kind: str = 'equation'


OUTPUTS: Tuple[Output, ...] = (
    Output('estimates', 'est_', 'model parameter estimates thetahat (eqs 36-37)',
           lambda i: i.parameter_names, lambda i: i.estimates, lambda i, h: h.theta,
           kind='model'),
    Output('parameters', 'par_', 'physical parameters computed from the estimates '
           "(the model's parameters block; NaN where undefined)",
           lambda i: i.physical_names, lambda i: i.physical(), lambda i, h: i.physical(h.theta),
           kind='physical'),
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


def history_columns(ident: 'Identifier', hist: 'History',
                    verdicts: Sequence = None) -> Tuple[Tuple[str, ...], np.ndarray]:
    """
    Return the CSV history's column names (prefix + name) and values of every output.

    With ``verdicts`` (:attr:`.guarded.Guard.verdicts`) also ``sd_<prefix><name>`` and
    ``trusted_<prefix><name>`` per value: the std and trust flag of :func:`marked_rows`.
    """
    names = tuple(o.prefix + n for o in OUTPUTS for n in o.names(ident))
    k = hist.t.shape[0]
    values = [np.asarray(o.rows(ident, hist), dtype=np.float64).reshape(k, -1)
              for o in OUTPUTS]
    if verdicts is not None:
        rows = marked_rows(ident, verdicts, k)
        for tag, part in (('sd_', 0), ('trusted_', 1)):
            names += tuple(tag + o.prefix + n for o in OUTPUTS for n in o.names(ident))
            values += [rows[o.topic][part] for o in OUTPUTS]
    return names, np.hstack(values)


def marked_rows(ident: 'Identifier', verdicts: Sequence,
                count: int) -> Dict[str, Tuple[np.ndarray, np.ndarray]]:
    """
    Return per output topic (std, trusted) arrays of ``count`` rows from batch verdicts.

    ``verdicts`` are (rows so far, :func:`marks`) in processing order
    (:attr:`.guarded.Guard.verdicts`): a verdict applies from the last row of its chunk
    to the row before the next verdict's, as identifier_node marks the sample that
    evaluated it and those after; rows before the first verdict are untrusted, std NaN.
    """
    out = {}
    for o in OUTPUTS:
        n = len(o.names(ident))
        out[o.topic] = (np.full((count, n), np.nan), np.zeros((count, n)))
    for i, (row, marked) in enumerate(verdicts):
        start = min(max(int(row) - 1, 0), count)
        end = count if i + 1 == len(verdicts) else min(max(int(verdicts[i + 1][0]) - 1, 0),
                                                       count)
        for topic, (std, ok) in marked.items():
            out[topic][0][start:end] = std
            out[topic][1][start:end] = ok
    return out


def marks(ident: 'Identifier', trust: 'Trust',
          std: Tuple[object, object] = None) -> Dict[str, Tuple[np.ndarray, np.ndarray]]:
    """
    Return per output topic ``(std, trusted)``: float arrays in the order of its names.

    ``trust`` is the verdict of the trust rule (:meth:`.guarded.Guard.verdict`): ``trusted``
    is 1.0 where it trusts the value, else 0.0; ``std`` is the law's standard deviation
    (``std``: :meth:`.identifier.Identifier.standard_deviations`, computed when None), NaN
    where there is none (the gradient laws, rls before its batches, an equation's value).
    """
    std_est, std_phys = ident.standard_deviations() if std is None else std
    ok = trust.trusted
    equations = {e.name: e.params for e in ident.model.equations}
    out = {}
    for o in OUTPUTS:
        names = tuple(o.names(ident))
        if o.kind == 'equation':
            flags = [all(ok.get(p, False) for p in equations.get(n, ())) for n in names]
            dev = None
        else:
            flags = [ok.get(n, False) for n in names]
            dev = std_est if o.kind == 'model' else std_phys
        sd = np.full(len(names), np.nan) if dev is None else np.asarray(dev, dtype=float)
        out[o.topic] = (sd, np.asarray(flags, dtype=float))
    return out
