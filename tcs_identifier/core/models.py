# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Identification models declared as data (YAML), compiled for the identifier.

A model file lists equations z_o' = theta^T phi_o (the noncanonical identification
representations (13)-(17), instances (36.1), (36.2), (39)-(41)): for each, the output
``z_o``, the regressors ``phi_o`` as expressions of measured signals (grammar:
:mod:`tcs_identifier.core.expressions`), the reference-model gain ``chi_o``, and then
initial estimates, adaptation gains, and the map from model parameters to physical
parameters.  See ``docs/models.md`` for the format and ``config/models/`` for the
shipped Examples 1 and 2.
"""

from dataclasses import dataclass, field
import math
import os
from pathlib import Path
from typing import Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

from . import expressions as ex
from .derive import AUTO
from .limits import MODEL_TERMS_MAX, SIGNAL_MAX, WINDOW_MAX
from .lookup import find_named, read_yaml
from .structures import compile_structures, Structures
from ..errors import TcsError

MODEL_KEYS = {'name', 'description', 'system', 'signals', 'constants', 'law', 'excitation',
              'equations', 'initial', 'gamma', 'parameters', 'references', 'interpolation',
              'bounds', 'structures'}
INTERPOLATIONS = ('linear', 'hold', 'auto')
EQUATION_KEYS = {'name', 'output', 'chi', 'regressors', 'description'}
DEFAULT_LAW = 'rls'
"""The law of a model file without ``law.type``: least squares, right on any plant's scale
(the paper's gradient law is ``type: gradient``; docs/laws.md)."""
EXCITATION_DEFAULTS = {'window': AUTO, 'threshold': 1.0e-4, 'direction_tolerance': 1.0e-6}
"""The identifiability test's defaults (core/identifiability.py).  direction_tolerance: any
real share of an unexcited direction leaves that much of the estimate undetermined, and the
law does not move it there, so it looks settled; 0.01 let b_y pass 75 % off (tracking,
g = g1 = 1.5 sin 0.03t) and two_layer's th2_l1_d1 48 % off (docs/models.md).  The window is
derived from the data unless given (:mod:`.derive`)."""
TIME_OPTIONS = {'power_window': 0.4, 'std_block': 0.1}
"""Law options in seconds that follow the excitation window when the file does not set them
(the shipped paper models' 20 s and 5 s of a 50 s window)."""


class ModelError(TcsError, ValueError):
    """A model file is malformed; the message names the file, the model and the field."""


@dataclass
class Equation:
    """One output equation z' = sum_i theta_i phi_i with its observer gain chi."""

    name: str
    output_text: str
    output: ex.Node
    chi: float
    params: Tuple[str, ...]
    regressors: Tuple[ex.Node, ...]
    regressor_texts: Tuple[str, ...]


@dataclass
class Model:
    """A compiled identification model (see module docstring)."""

    name: str
    source: str
    description: str
    system: str
    signals: Tuple[str, ...]
    constants: Dict[str, float]
    equations: Tuple[Equation, ...]
    params: Tuple[str, ...]
    initial: Dict[str, float]
    gamma: Dict[str, float]
    law: Dict[str, object]
    excitation: Dict[str, float]
    physical: Dict[str, ex.Node]
    physical_texts: Dict[str, str]
    interpolation: Dict[str, str] = field(default_factory=dict)
    bounds: Dict[str, Tuple[float, float]] = field(default_factory=dict)
    filters: List[ex.Filter] = field(default_factory=list)
    switching: List[ex.Node] = field(default_factory=list)
    raw: Dict[str, object] = field(default_factory=dict)
    structures: Optional[Structures] = None   # the analysis block (core/structures.py)
    auto: Dict[str, object] = field(default_factory=dict)
    """What is ``auto`` and still to be derived from data (:mod:`.derive`): ``constants``
    (names), ``chi`` (equation names), ``window`` (True); empty when resolved."""
    derived_law: Dict[str, float] = field(default_factory=dict)
    """Time options of the laws that the file does not set, from the window (TIME_OPTIONS)."""

    @property
    def output_names(self) -> Tuple[str, ...]:
        """Return the equation names (the paper's equation numbers for the shipped models)."""
        return tuple(e.name for e in self.equations)

    def physical_dependencies(self) -> Dict[str, Tuple[str, ...]]:
        """Model parameters each physical parameter is computed from."""
        return {k: tuple(sorted(v.names())) for k, v in self.physical.items()}


def unresolved(model: Model) -> str:
    """Return the fields of ``model`` still ``auto``, as a model file names them."""
    out = ['constants.%s' % c for c in model.auto.get('constants', ())]
    out += ["equation '%s': chi" % e for e in model.auto.get('chi', ())]
    if model.auto.get('window'):
        out.append('excitation.window')
    return ', '.join(out)


def model_search_path() -> List[Path]:
    """Folders searched for a model given by name, in order."""
    out = []
    for p in os.environ.get('TCS_MODEL_PATH', '').split(os.pathsep):
        if p:
            out.append(Path(p))
    try:
        from ament_index_python.packages import get_package_share_directory
        out.append(Path(get_package_share_directory('tcs_identifier')) / 'config' / 'models')
    except Exception:  # noqa: B902 - not installed through ament: fall through
        pass
    out.append(Path(__file__).resolve().parents[2] / 'config' / 'models')
    return out


def find_model(name_or_path: str) -> Path:
    """Resolve a shipped model name (``tracking``, ``corrector``) or a path to a file."""
    return find_named(name_or_path, model_search_path(), 'model', ModelError)


def load_model(name_or_path: Union[str, Path, Mapping[str, object]],
               overrides: Optional[Mapping[str, object]] = None) -> Model:
    """Read, validate and compile a model file; ``overrides`` replace top-level keys."""
    if isinstance(name_or_path, Mapping):
        return compile_model(dict(name_or_path), '<dict>')
    path = find_model(str(name_or_path))
    data = read_yaml(path, str(path), ModelError)
    if overrides:
        data = dict(data or {})
        data.update(overrides)
    return compile_model(data, str(path))


def _number(value: object, where: str, positive: bool = False, nonneg: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ModelError('%s: must be a number, got %r' % (where, value))
    v = float(value)
    if not math.isfinite(v):
        raise ModelError('%s: must be finite, got %r' % (where, value))
    if abs(v) > SIGNAL_MAX:
        raise ModelError('%s: %r is outside the admissible range |v| <= %g (core/limits.py)'
                         % (where, value, SIGNAL_MAX))
    if positive and v <= 0:
        raise ModelError('%s: must be > 0, got %r' % (where, value))
    if nonneg and v < 0:
        raise ModelError('%s: must be >= 0, got %r' % (where, value))
    return v


def _mapping(value: object, where: str) -> dict:
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise ModelError('%s: must be a mapping (key: value), got %r' % (where, value))
    return dict(value)


def _check_keys(d: Mapping[str, object], allowed: Iterable[str], where: str) -> None:
    extra = sorted(set(d) - set(allowed))
    if extra:
        raise ModelError("%s: unknown key '%s' (allowed: %s)"
                         % (where, extra[0], ', '.join(sorted(allowed))))


def time_options(block: Mapping[str, object], window: object) -> Dict[str, float]:
    """Return the TIME_OPTIONS the law block leaves unset, from ``window`` (1 s if auto)."""
    w = float(window) if isinstance(window, (int, float)) else 1.0
    return {k: f * w for k, f in TIME_OPTIONS.items() if k not in block}


def check_law(block: Mapping[str, object], where: str,
              derived: Optional[Mapping[str, float]] = None) -> Dict[str, object]:
    """
    Return the checked ``law:`` block: ``type`` plus every option of that law.

    The options and their checks are the law's own declaration
    (:mod:`tcs_identifier.core.laws`); ModelError names the field.  ``derived`` gives
    values of options the block does not set (the window's time options).
    """
    from .laws import LAWS
    kind = block.get('type', DEFAULT_LAW)
    if not isinstance(kind, str) or kind not in LAWS:
        raise ModelError("%s: type '%s' is not known (known: %s)"
                         % (where, kind, ', '.join(sorted(LAWS))))
    own = {o.name for o in LAWS[kind].options}
    given = dict({k: v for k, v in (derived or {}).items() if k in own}, **block)
    try:
        options = LAWS[kind].check_options(given)
    except ValueError as exc:
        raise ModelError('%s: %s' % (where, exc)) from None
    return dict(options, type=kind)


def compile_model(data: object, source: str) -> Model:
    """Validate a parsed model file and compile its expressions (see :func:`load_model`)."""
    if not isinstance(data, Mapping):
        raise ModelError('%s: a model file must be a YAML mapping' % source)
    name = str(data.get('name') or Path(source).stem)
    where0 = '%s: model %r' % (source, name)
    _check_keys(data, MODEL_KEYS, where0)
    constants = {}
    auto: Dict[str, object] = {}
    for k, v in _mapping(data.get('constants'), where0 + ': constants').items():
        if not str(k).isidentifier():
            raise ModelError("%s: constants: '%s' is not a valid name" % (where0, k))
        if v == AUTO:       # a filter pole from the data's bandwidth (core/derive.py)
            auto.setdefault('constants', []).append(str(k))
            v = 1.0
        constants[str(k)] = _number(v, '%s: constants: %s' % (where0, k))
    signals = data.get('signals')
    if signals is not None:
        if not isinstance(signals, list) or not all(isinstance(s, str) and s.isidentifier()
                                                    for s in signals):
            raise ModelError('%s: signals: must be a list of names' % where0)
        for s in signals:
            if s in constants or s in ex.FUNCTIONS:
                raise ModelError("%s: signals: '%s' clashes with a constant or function"
                                 % (where0, s))
    eqs_raw = data.get('equations')
    if not isinstance(eqs_raw, list) or not eqs_raw:
        raise ModelError('%s: equations: must be a non-empty list' % where0)
    terms = sum(len(e.get('regressors') or ()) for e in eqs_raw
                if isinstance(e, Mapping) and isinstance(e.get('regressors'), Mapping))
    if terms > MODEL_TERMS_MAX:
        raise ModelError('%s: equations: %d regressor terms, more than the %d a model may '
                         'have (its kernel compiles in about a minute at %d, the time growing '
                         'with the square; docs/models.md)'
                         % (where0, terms, MODEL_TERMS_MAX, MODEL_TERMS_MAX))

    exc = dict(EXCITATION_DEFAULTS)
    exc.update(_mapping(data.get('excitation'), where0 + ': excitation'))
    _check_keys(exc, set(EXCITATION_DEFAULTS), where0 + ': excitation')
    if exc['window'] == AUTO:   # two periods of the slowest excited frequency (core/derive.py)
        auto['window'] = True
        exc['window'] = 1.0
    exc['window'] = _number(exc['window'], where0 + ': excitation: window', positive=True)
    law_block = _mapping(data.get('law'), where0 + ': law')
    derived_law = time_options(law_block, exc['window'])
    law = check_law(law_block, where0 + ': law', derived_law)
    if exc['window'] > WINDOW_MAX:
        raise ModelError('%s: excitation: window: %r s is outside the admissible range '
                         '(at most %g s)' % (where0, exc['window'], WINDOW_MAX))
    exc['threshold'] = _number(exc['threshold'], where0 + ': excitation: threshold',
                               positive=True)
    exc['direction_tolerance'] = _number(exc['direction_tolerance'],
                                         where0 + ': excitation: direction_tolerance',
                                         positive=True)

    used_signals: List[str] = []
    params: List[str] = []
    equations = []
    seen_eq = set()
    for i, e in enumerate(eqs_raw):
        if not isinstance(e, Mapping):
            raise ModelError('%s: equations[%d]: must be a mapping' % (where0, i))
        ename = str(e.get('name', i + 1))
        where = "%s: equation '%s'" % (where0, ename)
        _check_keys(e, EQUATION_KEYS, where)
        if ename in seen_eq:
            raise ModelError('%s: duplicate equation name' % where)
        seen_eq.add(ename)
        if 'output' not in e:
            raise ModelError('%s: output: missing' % where)
        chi = e.get('chi', AUTO)
        if chi == AUTO:     # the data's bandwidth (core/derive.py)
            auto.setdefault('chi', []).append(ename)
            chi = 1.0
        chi = _number(chi, where + ': chi', positive=True)
        sig_names = signals if signals is not None else _free_names(e, constants)
        out_node = ex.parse(e['output'], where + ': output', sig_names, constants)
        regs = _mapping(e.get('regressors'), where + ': regressors')
        if not regs:
            raise ModelError('%s: regressors: at least one is needed' % where)
        pnames, nodes, texts = [], [], []
        for pname, text in regs.items():
            pname = str(pname)
            if not pname.isidentifier() or pname in constants or pname in sig_names:
                raise ModelError("%s: regressors: '%s' is not a valid parameter name"
                                 % (where, pname))
            node = ex.parse(text, "%s: regressor '%s'" % (where, pname), sig_names, constants)
            pnames.append(pname)
            nodes.append(node)
            texts.append(str(text))
            if pname not in params:
                params.append(pname)
        for n in [out_node] + nodes:
            for s in sorted(n.names()):
                if s not in used_signals:
                    used_signals.append(s)
        equations.append(Equation(ename, str(e['output']), out_node, chi, tuple(pnames),
                                  tuple(nodes), tuple(texts)))

    if signals is not None:
        used_signals = [s for s in signals if s in used_signals]
    initial = dict.fromkeys(params, 0.0)
    for k, v in _mapping(data.get('initial'), where0 + ': initial').items():
        if k not in initial:
            raise ModelError("%s: initial: '%s' is not a model parameter (parameters: %s)"
                             % (where0, k, ', '.join(params)))
        initial[k] = _number(v, '%s: initial: %s' % (where0, k))
    gamma = {p: float(law.get('gamma', 1.0)) for p in params}
    for k, v in _mapping(data.get('gamma'), where0 + ': gamma').items():
        if k not in gamma:
            raise ModelError("%s: gamma: '%s' is not a model parameter (parameters: %s)"
                             % (where0, k, ', '.join(params)))
        gamma[k] = _number(v, '%s: gamma: %s' % (where0, k), positive=True)

    bounds = _bounds(data.get('bounds'), where0 + ': bounds', initial)
    interpolation = {}
    for k, v in _mapping(data.get('interpolation'), where0 + ': interpolation').items():
        if k not in used_signals:
            raise ModelError("%s: interpolation: '%s' is not a signal the model uses (signals: %s)"
                             % (where0, k, ', '.join(used_signals)))
        if v not in INTERPOLATIONS:
            raise ModelError('%s: interpolation: %s: must be one of %s, got %r'
                             % (where0, k, ', '.join(INTERPOLATIONS), v))
        interpolation[str(k)] = v

    physical, physical_texts = {}, {}
    for k, v in _mapping(data.get('parameters'), where0 + ': parameters').items():
        node = ex.parse(v, "%s: parameters: '%s'" % (where0, k), (), constants, params,
                        allow_filters=False)
        physical[str(k)] = node
        physical_texts[str(k)] = str(v)

    model = Model(name=name, source=source, description=str(data.get('description', '')),
                  system=str(data.get('system', name)), signals=tuple(used_signals),
                  constants=constants, equations=tuple(equations), params=tuple(params),
                  initial=initial, gamma=gamma, law=law, excitation=exc, physical=physical,
                  physical_texts=physical_texts, interpolation=interpolation, bounds=bounds,
                  raw=dict(data), auto=auto, derived_law=derived_law)
    model.structures = compile_structures(
        data.get('structures'), where0, tuple(signals or used_signals), constants,
        model.output_names, model.params, tuple(physical), ModelError)
    _index_filters(model)
    return model


def _bounds(value, where: str, initial: Mapping[str, float]) -> Dict[str, Tuple[float, float]]:
    """
    Check the ``bounds`` block: model parameter -> [low, high] (null: unbounded that side).

    The robust modifications project onto these boxes (docs/laws.md); the initial
    estimate must lie inside.
    """
    out = {}
    for k, v in _mapping(value, where).items():
        if k not in initial:
            raise ModelError("%s: '%s' is not a model parameter (parameters: %s)"
                             % (where, k, ', '.join(initial)))
        if not isinstance(v, (list, tuple)) or len(v) != 2:
            raise ModelError('%s: %s: must be [low, high], got %r' % (where, k, v))
        lo = -math.inf if v[0] is None else _number(v[0], '%s: %s: low' % (where, k))
        hi = math.inf if v[1] is None else _number(v[1], '%s: %s: high' % (where, k))
        if not lo < hi:
            raise ModelError('%s: %s: low must be < high, got %r' % (where, k, list(v)))
        if not lo <= initial[k] <= hi:
            raise ModelError('%s: %s: the initial estimate %r is outside [%r, %r]'
                             % (where, k, initial[k], lo, hi))
        out[str(k)] = (lo, hi)
    return out


def _free_names(eq: Mapping[str, object], constants: Mapping[str, float]) -> Sequence[str]:
    """Without a ``signals`` list, every unknown name in an equation is a signal."""
    import ast
    names = set()
    texts = [eq.get('output', '')] + list(_mapping(eq.get('regressors'), 'regressors').values())
    for t in texts:
        try:
            tree = ast.parse(str(t).strip(), mode='eval')
        except SyntaxError:
            continue   # reported by the parser with its position
        for n in ast.walk(tree):
            if isinstance(n, ast.Name) and n.id not in constants and n.id not in ex.FUNCTIONS:
                names.add(n.id)
    return tuple(sorted(names))


def _index_filters(model: Model) -> None:
    """Give every distinct filter one state slot, inner filters first; find switch points."""
    slots: Dict[str, int] = {}
    ordered: List[ex.Filter] = []
    switching: Dict[str, ex.Node] = {}
    roots = []
    for e in model.equations:
        roots.append(e.output)
        roots.extend(e.regressors)
    for root in roots:
        for f in ex.filters_in(root):
            if f.key not in slots:
                slots[f.key] = len(ordered)
                ordered.append(f)
            f.index = slots[f.key]
        for arg in ex.switching_arguments(root):
            switching.setdefault(arg.key, arg)
    model.filters = ordered
    model.switching = list(switching.values())
