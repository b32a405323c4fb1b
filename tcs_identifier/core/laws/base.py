# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
What an adaptation law is: its options, its state, its step; and the registry of laws.

A law is one class in one file, registered with :func:`register`.  The class declares

- ``name``: the value of ``law.type`` in a model file (and of identifier_node's ``law``);
- ``options``: a tuple of :class:`Option` (name, default, check, description, and what
  identifier_node needs to declare it as the ROS parameter ``law.<name>``).  The model
  file's ``law:`` block, :meth:`Identifier.set_gains
  <tcs_identifier.core.identifier.Identifier.set_gains>` and identifier_node's ``law.*``
  parameters are all checked by these declarations, nowhere else;
- ``step``: a numba function advancing the law over one piece of a sample interval,

      step(h, pa, pb, za, zb, state, params, adapt) -> None

  with ``h`` the piece's length [s], ``pa``/``pb`` the regressors phi (m, n) and
  ``za``/``zb`` the outputs z (m,) at the piece's two ends, ``state`` the law's float
  array (changed in place), ``params`` the float array of :meth:`Law.params` and
  ``adapt`` False while adaptation is frozen (the observer zhat still runs).  The
  identifier's kernel (:mod:`tcs_identifier.core.kernel`) calls it for every piece, so
  a law owns the continuous-time integration of its own equations over the piece.  It
  is a module-level ``numba.njit(cache=True)`` function: the generated kernel imports
  it by module and name;
- ``switching`` (optional, default False): True for a step that also takes the model's
  switching arguments, ``step(h, pa, pb, za, zb, xa, xb, last, state, params, adapt)``
  with ``xa``/``xb`` their values at the piece's ends and ``last`` True for the piece
  that ends at the sample; such a law gets the model's relay information
  (:func:`tcs_identifier.core.relays.relays`) through :meth:`Law.bind_relays`;
- ``signals`` (optional, default False): True for a step that also takes the measured
  values ``v`` of the sample (after ``last`` if ``switching``, else after ``zb``); such a
  law learns the sample interval and the model's noise response through
  :meth:`Law.bind_interval`;
- ``requires`` (optional, default none): modules the step needs besides numba and numpy
  (rls: scipy, through which numba's ``np.linalg`` calls LAPACK); the identifier checks
  them before it compiles the kernel, so a missing one is one line
  (:func:`tcs_identifier.dependencies.require`), not a numba fatal error;
- ``state_layout``: the parts of ``state``.  The first n entries are the estimates
  thetahat and the next m the model outputs zhat (the identifier reads them there, and
  keeps them when the law is switched at run time); what follows is the law's own.

Laws of other packages register through the entry-point group ``tcs_identifier.laws``
(each entry point names a module or a class; loading it registers the law).
"""

from dataclasses import dataclass
import math
import sys
from typing import Callable, ClassVar, Dict, Mapping, Optional, Sequence, Tuple, Type

import numpy as np

Check = Callable[[object], object]
"""An option's check: return the normalised value or raise ValueError saying what is wrong."""


@dataclass(frozen=True)
class Option:
    """
    One option of a law: how a model file, the identifier and identifier_node see it.

    ``default`` None means the law derives the value from its other options
    (:meth:`Law.complete`).  ``kind`` is the ROS parameter type (float, int, str or
    bool), ``limits`` its range and ``choices`` its allowed strings; ``parameter``
    False keeps the option out of identifier_node's ``law.*`` parameters (``gamma``, the
    model file's default gain, is there as one ``gamma.<parameter>`` per parameter).
    """

    name: str
    default: object
    check: Check
    description: str
    kind: type = float
    limits: Optional[Tuple[float, float]] = None
    choices: Tuple[str, ...] = ()
    parameter: bool = True

    def normalise(self, value: object) -> object:
        """Return the checked value; ValueError naming the option otherwise."""
        try:
            return self.check(value)
        except ValueError as exc:
            raise ValueError('%s %s' % (self.name, exc)) from None


def number(low: float = -math.inf, strict: bool = False, high: float = math.inf) -> Check:
    """Return a check for a finite real number >= ``low`` (> if ``strict``), <= ``high``."""
    def check(value: object) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError('must be a number, got %r' % (value,))
        v = float(value)
        if not math.isfinite(v):
            raise ValueError('must be finite, got %r' % (value,))
        if v < low or (strict and v == low):
            raise ValueError('must be %s %g, got %r' % ('>' if strict else '>=', low, value))
        if v > high:
            raise ValueError('must be <= %g, got %r' % (high, value))
        return v
    return check


def choice(*allowed: str) -> Check:
    """Return a check for one of the strings ``allowed``."""
    def check(value: object) -> str:
        if value not in allowed:
            raise ValueError('must be %s, got %r'
                             % (' or '.join("'%s'" % a for a in allowed), value))
        return str(value)
    return check


def boolean(value: object) -> bool:
    """Check a true/false option."""
    if not isinstance(value, bool):
        raise ValueError('must be true or false, got %r' % (value,))
    return value


POSITIVE = (0.0, 1e12)
"""ROS range of a positive option (rclpy ranges are closed; the check refuses 0)."""


def real(name: str, default: Optional[float], description: str, low: float = 0.0,
         strict: bool = False) -> Option:
    """
    Return a float option checked by ``number(low, strict)``, ROS range [low, 1e12].

    The common case of a law option: a real number >= ``low`` (> ``low`` if ``strict``).
    """
    return Option(name, default, number(low, strict), description, float, (low, POSITIVE[1]))


GAMMA = Option('gamma', 1.0, number(0.0, strict=True),
               'Default adaptation gain gamma of every parameter (> 0); the model '
               "file's gamma block overrides it per parameter.", float, POSITIVE,
               parameter=False)


class Law:
    """
    Base of every adaptation law (module docstring: the contract).

    An instance holds the gains of one model: ``chi`` (m,) per equation, ``gamma`` (n,)
    per parameter, ``chi_p`` (n,) the mean chi of the equations each parameter is in,
    and the checked ``options``.
    """

    name: ClassVar[str] = ''
    options: ClassVar[Tuple[Option, ...]] = (GAMMA,)
    step: ClassVar[Callable]
    switching: ClassVar[bool] = False
    signals: ClassVar[bool] = False
    requires: ClassVar[Tuple[str, ...]] = ()

    def __init__(self, n_params: int, n_outputs: int, chi: np.ndarray, gamma: np.ndarray,
                 chi_per_param: np.ndarray, options: Mapping[str, object]) -> None:
        """Store the gains; ``options`` must come from :meth:`check_options`."""
        self.n = n_params
        self.m = n_outputs
        self.chi = np.asarray(chi, dtype=float)
        self.gamma = np.asarray(gamma, dtype=float)
        self.chi_p = np.asarray(chi_per_param, dtype=float)
        self.opts = dict(options)
        # The model's initial estimates and bounds (robust modifications, :mod:`.robust`).
        self.theta_ref = np.zeros(n_params)
        self.lower = np.full(n_params, -np.inf)
        self.upper = np.full(n_params, np.inf)

    def bind(self, theta_ref: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> None:
        """Give the law the model's initial estimates and parameter bounds (before params())."""
        self.theta_ref = np.asarray(theta_ref, dtype=float)
        self.lower = np.asarray(lower, dtype=float)
        self.upper = np.asarray(upper, dtype=float)

    def bind_relays(self, relays: object) -> None:
        """Give the law the model's relays (:class:`..relays.Relays`); the base ignores them."""

    def bind_filters(self, poles: Tuple[float, ...]) -> None:
        """Give the law the poles mu of the model's filters (eq 35); the base ignores them."""

    def bind_signals(self, count: int) -> None:
        """Give the law the number of measured signals (before its state); the base ignores it."""

    def bind_interval(self, h: Optional[float], kernel: object) -> None:
        """
        Give a law with ``signals`` the sample interval h of the segment and the kernel.

        None: a new segment whose interval is not known yet.  The base ignores it.
        """

    def hold(self) -> float:
        """Return how long the estimates are held after a start [s] (the ``warmup`` option)."""
        return float(self.opts.get('warmup') or 0.0)

    def bias_status(self, state: np.ndarray) -> Optional[str]:
        """Return what a noise-bias compensation did at the last sample; None: the law has none."""
        return None

    def set_estimates(self, state: np.ndarray, theta: np.ndarray) -> None:
        """Replace thetahat in ``state`` (the divergence guard restores good estimates)."""
        state[:self.n] = theta

    def covariance(self, state: np.ndarray) -> Optional[np.ndarray]:
        """Return Cov(thetahat) from the state, or None if the law cannot tell (the default)."""
        return None

    # -- options ---------------------------------------------------------------------------

    @classmethod
    def option(cls, name: str) -> Option:
        """Return the declaration of option ``name``; KeyError if the law has none."""
        for o in cls.options:
            if o.name == name:
                return o
        raise KeyError(name)

    @classmethod
    def check_options(cls, given: Mapping[str, object],
                      base: Optional[Mapping[str, object]] = None) -> Dict[str, object]:
        """
        Return a complete, checked option set: ``base`` (defaults if None) updated by ``given``.

        Raises ValueError naming the first unknown or bad option.  ``type`` is accepted
        when it names this law.
        """
        names = [o.name for o in cls.options]
        out: Dict[str, object] = {}
        for o in cls.options:
            out[o.name] = o.default if base is None else base.get(o.name, o.default)
        for k, v in given.items():
            if k == 'type':
                if v != cls.name:
                    raise ValueError("type: %r is not law '%s'" % (v, cls.name))
                continue
            if k not in names:
                raise ValueError("unknown key '%s' (allowed: %s)"
                                 % (k, ', '.join(sorted(names + ['type']))))
            out[k] = v
        cls.complete(out)
        for o in cls.options:
            out[o.name] = o.normalise(out[o.name])
        return out

    @classmethod
    def complete(cls, options: Dict[str, object]) -> None:
        """Fill derived defaults (options left None) in place; the base derives nothing."""

    # -- state and parameters --------------------------------------------------------------

    def state_layout(self) -> Tuple[Tuple[str, int], ...]:
        """Parts of the state array in order: (name, size); theta and zhat come first."""
        return (('theta', self.n), ('zhat', self.m))

    @property
    def state_size(self) -> int:
        """Length of the state array."""
        return sum(size for _, size in self.state_layout())

    def new_state(self, zhat0: np.ndarray, theta0: np.ndarray) -> np.ndarray:
        """Return a fresh state: thetahat = theta0, zhat = zhat0, the law's own part zero."""
        s = np.zeros(self.state_size)
        s[:self.n] = theta0
        s[self.n:self.n + self.m] = zhat0
        return s

    def params(self) -> np.ndarray:
        """Return the float parameter array the step function reads."""
        raise NotImplementedError


LAWS: Dict[str, Type[Law]] = {}
"""Registered laws by name (``law.type``)."""


def register(cls: Type[Law]) -> Type[Law]:
    """Class decorator: add a law to :data:`LAWS` under ``cls.name``."""
    step = getattr(cls, 'step', None)
    fn = getattr(step, 'py_func', None)
    if not cls.name or fn is None:
        raise TypeError('law %r needs a name and a numba step function' % cls)
    if getattr(sys.modules.get(fn.__module__), fn.__name__, None) is not step:
        raise TypeError('the step function of law %r must be defined at module level'
                        % cls.name)
    for o in cls.options:
        if o.default is not None:
            o.normalise(o.default)
    LAWS[cls.name] = cls
    return cls


def parameter_options(laws: Sequence[Type[Law]]) -> Dict[str, Option]:
    """
    Return the union of the laws' node-parameter options by name (``law.<name>``).

    An option name means one thing across laws: declarations with the same name must
    agree in kind, else TypeError.
    """
    out: Dict[str, Option] = {}
    for law in laws:
        for o in law.options:
            if not o.parameter:
                continue
            seen = out.get(o.name)
            if seen is not None and seen.kind is not o.kind:
                raise TypeError("law option '%s' is a %s in one law and a %s in another"
                                % (o.name, seen.kind.__name__, o.kind.__name__))
            out.setdefault(o.name, o)
    return out
