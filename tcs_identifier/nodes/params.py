# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Declaring and validating ROS parameters: descriptors with ranges, one-line errors.

Each node lists its parameters as :class:`ParamSpec` rows (name, default, meaning, range,
read-only); :func:`declare_all` declares them with descriptors, so ``ros2 param describe``
shows the meaning and the range, and turns rclpy's exceptions about a bad value given at
start (``--params-file``, ``-p``) into a :class:`ConfigError` that names the parameter.
:func:`add_validator` routes every later change through the node's own check, which
rejects it with a reason and leaves the node unchanged.
"""

from dataclasses import dataclass
from typing import Callable, Dict, List, Mapping, Optional, Sequence, Tuple

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rcl_interfaces.msg import SetParametersResult
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.exceptions import ParameterException

from rclpy.parameter import Parameter

from tcs_identifier.core.safeyaml import load_yaml, YamlError
from tcs_identifier.errors import TcsError


class ConfigError(TcsError, ValueError):
    """A bad parameter value; the one-line message names the parameter."""


@dataclass(frozen=True)
class ParamSpec:
    """One declared parameter: name, default (its type is the parameter's), meaning."""

    name: str
    default: object
    description: str
    limits: Optional[Tuple[float, float]] = None
    read_only: bool = False
    constraints: str = ''

    @property
    def type_name(self) -> str:
        """Return the ROS type name of the default ('double', 'integer', ...)."""
        return _type_name(self.default)


def _type_name(value) -> str:
    if isinstance(value, bool):
        return 'bool'
    if isinstance(value, int):
        return 'integer'
    if isinstance(value, float):
        return 'double'
    if isinstance(value, str):
        return 'string'
    return type(value).__name__


def descriptor(spec: ParamSpec) -> ParameterDescriptor:
    """Return the ParameterDescriptor of a spec (range, read-only, constraints)."""
    d = ParameterDescriptor(description=spec.description, read_only=spec.read_only,
                            additional_constraints=spec.constraints)
    if spec.limits is not None:
        lo, hi = spec.limits
        if isinstance(spec.default, bool):
            pass
        elif isinstance(spec.default, int):
            d.integer_range = [IntegerRange(from_value=int(lo), to_value=int(hi), step=1)]
        elif isinstance(spec.default, float):
            d.floating_point_range = [FloatingPointRange(from_value=float(lo),
                                                         to_value=float(hi), step=0.0)]
    return d


def overrides(node) -> Dict[str, object]:
    """Return the parameter values given at start (params files and ``-p``) by name."""
    # rclpy keeps them in a private attribute and has no public accessor (Jazzy).
    raw = getattr(node, '_parameter_overrides', None) or {}
    return {name: p.value for name, p in raw.items()}


_FALLBACK: Dict[str, object] = {}


def set_fallback(values: Mapping[str, object]) -> None:
    """
    Set parameter values a node takes where nothing given at start sets them.

    The process's node was renamed: these are its default name's parameter-file sections
    (:func:`tcs_identifier.nodes.sections.fallback_parameters`), which rcl no longer
    applies to it.
    """
    _FALLBACK.clear()
    _FALLBACK.update(values)


def _adopt_fallback(node) -> None:
    raw = getattr(node, '_parameter_overrides', None)
    if raw is None:
        return
    for name, value in _FALLBACK.items():
        if name not in raw:
            try:
                raw[name] = Parameter(name, value=value)
            except TypeError:       # a value rcl would refuse too (a mixed list)
                continue


def declare_all(node, specs: Sequence[ParamSpec]) -> Dict[str, object]:
    """Declare the specs on ``node``; return their values. Raises :class:`ConfigError`."""
    _adopt_fallback(node)
    out = {}
    for spec in specs:
        try:
            out[spec.name] = node.declare_parameter(spec.name, spec.default,
                                                    descriptor(spec)).value
        except ParameterException as exc:
            raise ConfigError(_explain(node, spec, exc)) from None
    return out


def _explain(node, spec: ParamSpec, exc: ParameterException) -> str:
    given = overrides(node).get(spec.name)
    if isinstance(exc, InvalidParameterTypeException):
        hint = ''
        if spec.type_name == 'double' and isinstance(given, int) and not isinstance(given,
                                                                                    bool):
            hint = ' (write %d.0, not %d)' % (given, given)
        return ('parameter %r must be a %s, got %r (%s)%s'
                % (spec.name, spec.type_name, given, _type_name(given), hint))
    if isinstance(exc, InvalidParameterValueException) and spec.limits is not None:
        return ('parameter %r must be in [%s, %s], got %r'
                % (spec.name, _num(spec.limits[0]), _num(spec.limits[1]), given))
    return 'parameter %r: %s' % (spec.name, exc)


def _num(x) -> str:
    return '%g' % x


def unknown_overrides(node, prefixes: Sequence[str] = ()) -> List[str]:
    """
    Return parameters given at start that the node did not declare.

    With ``prefixes``, only names starting with one of them are returned (e.g. a typo in
    ``signal_map.<name>``); without, every undeclared name.
    """
    names = [n for n in overrides(node) if not node.has_parameter(n)]
    if prefixes:
        names = [n for n in names if any(n.startswith(p) for p in prefixes)]
    return sorted(names)


def add_validator(node, apply: Callable[[Dict[str, object]], None]) -> None:
    """
    Route every parameter change through ``apply(changes)``.

    ``changes`` maps the names being set to their new values (rclpy has already checked
    type, range and read-only).  ``apply`` either takes them all or raises
    :class:`ConfigError` (or ValueError) and changes nothing; the change is then rejected
    with that message as the reason.
    """
    def callback(params):
        try:
            apply({p.name: p.value for p in params})
        except (ConfigError, ValueError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(callback)


def values_of(node, names) -> Dict[str, object]:
    """Return the current values of declared parameters by name."""
    return {n: node.get_parameter(n).value for n in names}


def parse_yaml(text: str, name: str):
    """Parse a YAML/JSON string parameter (the safe loader); an empty string gives None."""
    if text is None or not str(text).strip():
        return None
    try:
        return load_yaml(str(text), 'parameter %r' % name)
    except YamlError as exc:
        raise ConfigError('parameter %r is not valid YAML: %s' % (name, exc.problem)) from None


def require_mapping(value, name: str) -> Mapping:
    """Check that a parsed YAML parameter is a mapping."""
    if not isinstance(value, Mapping):
        raise ConfigError('parameter %r must be a YAML mapping ({key: value, ...}), got %r'
                          % (name, value))
    return value
