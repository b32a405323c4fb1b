# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The system registry: every fact about a simulated system, declared once.

A :class:`System` holds what plant_node, ``tcs-simulate``, ``tcs-demo`` and the input
presets need to know about one system: the plant class, its measured signals and inputs,
its true parameters with their defaults and help, the paper's inputs and named input
presets, the identification model and the default run length.  Nothing else names a
system: adding one (or a parameter of one, such as a cross-connection variant) is one
entry of :data:`SYSTEMS` plus its plant class (:mod:`.plants`), its test and its docs.

Structured systems (``layered``) take their parameters as one mapping (``structure``,
:mod:`.layered`) instead of flat numbers; their signal names follow from the structure.
"""

from collections.abc import Mapping
from dataclasses import dataclass, field
import math
from typing import Any, Callable, Dict, Optional, Tuple

from tcs_identifier.core.layered import (
    check_keys, finite, is_number, layered_config, LAYERED_DEFAULT, PlantConfigError)
from tcs_identifier.core.plants import (
    CORRECTOR_DEFAULTS, CorrectorPlant, LayeredPlant, Plant, TRACKING_CROSS, TRACKING_DEFAULTS,
    TrackingPlant)
from tcs_identifier.core.signals import make_signal, PAPER_EXAMPLE1_G, PAPER_EXAMPLE1_G1
from tcs_identifier.core.signals import PAPER_EXAMPLE2_G, Signal, SignalSpecError

__all__ = ['DEFAULT_MAX_STEP', 'NAMES', 'SYSTEMS', 'System', 'get', 'make_plant', 'multisine']

#: Largest RK4 substep of a simulation [s] unless one is given.
DEFAULT_MAX_STEP = 1e-3


def multisine(*components: Tuple[float, float], phase: float = 0.0) -> dict:
    """Return a multisine spec from (amplitude, omega) pairs."""
    return {'type': 'multisine',
            'components': [{'amplitude': float(a), 'omega': float(w), 'phase': phase}
                           for a, w in components]}


@dataclass(frozen=True)
class System:
    """
    One simulated system (module docstring).

    ``plant(parameters, inputs, max_step)`` builds the plant from checked parameters
    (flat numbers by name, or the normalised structure); ``signals`` are the measured
    signals in output order (empty for a structured system: they follow the structure);
    ``parameters`` the defaults of the true parameters and ``parameter_help`` a line on
    each; ``paper_inputs`` the paper's input specs, the default; ``presets`` named input
    sets (None: the paper's); ``model`` the shipped identification model, if any;
    ``duration`` the default run length of ``tcs-demo`` [s].
    """

    name: str
    description: str
    plant: Callable[..., Plant]
    inputs: Tuple[str, ...]
    signals: Tuple[str, ...] = ()
    parameters: Mapping = field(default_factory=dict)
    parameter_help: Mapping = field(default_factory=dict)
    paper_inputs: Mapping = field(default_factory=dict)
    presets: Mapping = field(default_factory=dict)
    model: Optional[str] = None
    duration: float = 300.0
    structure: Optional[Mapping] = None
    structure_help: str = ''
    choices: Mapping = field(default_factory=dict)   # name: allowed strings (first: default)

    @property
    def structured(self) -> bool:
        """Return True if the parameters are one structured mapping (``layered``)."""
        return self.structure is not None

    def checked_parameters(self, given: Any) -> Any:
        """Return the plant's parameters: the defaults updated by ``given``, checked."""
        if self.structured:
            return layered_config(given)
        out = dict(self.parameters)
        if given is None:
            return out
        check_keys(given, tuple(self.parameters) + tuple(self.choices), '')
        for key, value in given.items():
            if key in self.choices:
                if value not in self.choices[key]:
                    raise PlantConfigError('parameter %r must be one of %s, got %r'
                                           % (key, ', '.join(self.choices[key]), value))
                out[key] = value
            else:
                out[key] = finite(value, key)
        return out

    def input_signals(self, given: Optional[Mapping]) -> Dict[str, Signal]:
        """Return the input Signals: the paper's, with ``given`` specs by name replacing them."""
        specs = dict(self.paper_inputs)
        if given is not None:
            if not isinstance(given, Mapping):
                raise PlantConfigError('inputs must be a mapping of input name to signal spec')
            for name, spec in given.items():
                if name not in specs:
                    raise PlantConfigError('unknown input %r for system %r (inputs: %s)'
                                           % (name, self.name, ', '.join(specs)))
                specs[name] = spec
        out = {}
        for name, spec in specs.items():
            try:
                out[name] = spec if isinstance(spec, Signal) else make_signal(spec, name)
            except SignalSpecError as exc:
                raise PlantConfigError(str(exc)) from None
        return out

    def preset(self, name: str) -> Optional[dict]:
        """Return the input specs of the named preset; None means the paper's inputs."""
        try:
            return self.presets[name]
        except KeyError:
            raise KeyError('no input preset %r for system %r (presets: %s)' % (
                name, self.name, ', '.join(sorted(self.presets)) or 'none')) from None


SYSTEMS: Dict[str, System] = {s.name: s for s in (
    System(
        'tracking', 'target-angle tracking system, eqs (31)-(34)', TrackingPlant,
        inputs=('g', 'g1'), signals=('g', 'g1', 'x', 'x1', 'y', 'y1'),
        parameters=TRACKING_DEFAULTS,
        parameter_help={
            'a_x': 'a_x of eqs (31), (33): pole of the x channels',
            'b_x': 'b_x of eqs (31), (33): gain of the x channels',
            'a_y': 'a_y of eqs (32), (34): damping of the y channels',
            'b_y': 'b_y of eqs (32), (34): gain of the y channels',
            'k': 'k of eqs (32), (34): derivative gain of the cross-connections',
        },
        paper_inputs={'g': PAPER_EXAMPLE1_G, 'g1': PAPER_EXAMPLE1_G1},
        presets={'paper': None,    # g = g1 = 1.5 sin(0.1 pi t): (36.2) not identifiable
                 'rich': {'g': multisine((1.0, 0.2), (1.0, 0.9), (1.0, 5.0)),
                          'g1': multisine((1.0, 7.0), (1.0, 7.7))}},
        model='tracking', duration=300.0,
        choices={'cross': TRACKING_CROSS}),      # (34) as printed, or its symmetric variant
    System(
        'corrector', 'pseudo-linear two-channel corrector, eq (38)', CorrectorPlant,
        inputs=('g',), signals=('g', 'x1', 'x2', 'x6'),
        parameters=CORRECTOR_DEFAULTS,
        parameter_help={
            'alpha1': 'alpha1 of eq (38): pole of the x1 channel',
            'beta1': 'beta1 of eq (38): gain of the x1 channel',
            'alpha2': 'alpha2 of eq (38): pole of the x2 channel',
            'mu2': 'mu2 of eq (38): derivative gain of the x2 channel (not in the paper)',
            'beta2': 'beta2 of eq (38): gain of the x2 channel',
            'alpha01': 'alpha01 of eq (38): damping of the plant x6',
            'alpha02': 'alpha02 of eq (38): stiffness of the plant x6',
            'beta0': 'beta0 of eq (38): gain of the plant x6',
        },
        paper_inputs={'g': PAPER_EXAMPLE2_G},
        presets={'paper': None,    # g = sin(0.05 pi t)
                 'rich': {'g': multisine((1.0, 0.3), (0.6, 1.1), (0.4, 2.9))}},
        model='corrector', duration=1000.0),
    System(
        'layered', 'n-layer two-channel system with cross-connections, eqs (1)-(2)',
        LayeredPlant, inputs=('g1', 'g2'),
        paper_inputs={'g1': PAPER_EXAMPLE1_G, 'g2': PAPER_EXAMPLE1_G1},
        structure=LAYERED_DEFAULT,
        structure_help='Structure of the layered system as a YAML mapping {layers: [{A, B, '
                       'C}, ...], cross: [...], channels: {...}} (docs/signals_and_plants.md); '
                       'empty = the default two-layer system'),
)}


def _register_described() -> None:
    """Register the shipped described systems (config/systems, docs/systems.md)."""
    from tcs_identifier.core.structure import registry
    for entry in registry.shipped():
        SYSTEMS.setdefault(entry.name, entry)


_register_described()

#: The names of the registered systems, in registry order.
NAMES: Tuple[str, ...] = tuple(SYSTEMS)


def get(name: str) -> System:
    """
    Return a registered system; PlantConfigError naming the known ones otherwise.

    A name that is no registered system but a description file (docs/systems.md) is
    registered on first use, under that name and under the description's own name.
    """
    try:
        return SYSTEMS[name]
    except (KeyError, TypeError):
        pass
    from tcs_identifier.core.structure import registry
    entry = registry.described(name) if isinstance(name, str) else None
    if entry is None:
        raise PlantConfigError('unknown system %r (one of: %s; or a system description file, '
                               'docs/systems.md)' % (name, ', '.join(NAMES))) from None
    registry.check_name(entry, name)
    SYSTEMS[name] = SYSTEMS[entry.name] = entry
    return entry


def make_plant(system: str, parameters: Any = None, inputs: Optional[Mapping] = None,
               max_step: Optional[float] = None) -> Plant:
    """
    Build a plant of a registered system (its facts: :data:`SYSTEMS`).

    ``parameters`` overrides the defaults by name (flat systems) or is the structured
    mapping {layers, cross, channels} (``layered``, docs/signals_and_plants.md).
    ``inputs`` maps input names to signal specs or Signals; ``max_step`` (default 1e-3 s)
    bounds the RK4 substep.  Raises PlantConfigError naming the offending field.
    """
    entry = get(system)
    if max_step is None:
        max_step = DEFAULT_MAX_STEP
    if not is_number(max_step) or not math.isfinite(max_step) or not max_step > 0:
        raise PlantConfigError('max_step must be a positive number, got %r' % (max_step,))
    signals = entry.input_signals(inputs)
    return entry.plant(entry.checked_parameters(parameters), signals, float(max_step))
