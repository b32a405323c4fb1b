# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Described systems as entries of the system registry (:mod:`tcs_identifier.core.systems`).

A shipped description (``config/systems/*.yaml``) is registered by name when the registry
is imported; any other description file is registered the first time it is named (by its
path, as ``tcs-simulate mine.yaml`` or ``plant_node -p system:=mine.yaml`` do).  Its entry
says what plant_node, ``tcs-simulate`` and ``tcs-demo`` need: the plant built from the
description, the measured signals, the inputs and their default signals (the
description's), the named physical parameters with their true values, the generated model
(``config/models/<name>.yaml``, if shipped) and the suggested run length.
"""

import dataclasses
from typing import List, Optional

from .description import DescriptionError, load_system, System as Description
from .description import system_search_path
from .plant import linear_part, SystemPlant
from ..layered import PlantConfigError
from ..lookup import names_in
from ..signals import PAPER_EXAMPLE1_G


def entry(desc: Description):
    """Return the registry entry of a description (a ``tcs_identifier.core.systems.System``)."""
    from ..models import find_model, ModelError
    from ..systems import System
    missing = [g for g in desc.input_names if g not in desc.inputs]
    if missing:
        raise PlantConfigError('%s: system %r: inputs.%s is missing (every input needs a '
                               'default signal spec)' % (desc.source, desc.name, missing[0]))
    try:
        model: Optional[str] = desc.name if find_model(desc.name) else None
    except ModelError:
        model = None

    def plant(parameters, inputs, max_step):
        return SystemPlant(dataclasses.replace(desc, parameters=dict(parameters)), inputs,
                           max_step)

    return System(
        desc.name, 'described system, %s (docs/systems.md)' % desc.source, plant,
        inputs=desc.input_names, signals=desc.measured, parameters=dict(desc.parameters),
        parameter_help={k: 'physical parameter %s of %s' % (k, desc.source)
                        for k in desc.parameters},
        paper_inputs=dict(desc.inputs), model=model,
        # 'rich': the description's inputs; 'paper': the paper's single sinusoid of
        # Example 1 on every input (the bad case: too few frequencies for most models)
        presets={'rich': None, 'paper': {g: PAPER_EXAMPLE1_G for g in desc.input_names}},
        duration=float(desc.simulation.get('duration', 300.0)))


def check_name(reg, given: str) -> None:
    """Refuse a description whose name is taken by another registered system (one line)."""
    from ..systems import SYSTEMS
    taken = SYSTEMS.get(reg.name)
    if taken is not None and not same_system(taken, reg):
        raise PlantConfigError(
            '%s: the name %r is taken by the registered system %r (%s); rename the '
            'description' % (given, reg.name, taken.name, taken.description))


def check(desc: Description, given: str):
    """
    Return the registry entry of a description after the checks of every simulation.

    The name must not be taken by another system (:func:`check_name`), the differentiating
    links must not form a loop and the linear part must be stable
    (:func:`.plant.linear_part`): ``tcs-model generate`` refuses what ``tcs-simulate``
    refuses, with the same line.  ``given`` is the name or path as the user gave it.
    """
    reg = entry(desc)
    check_name(reg, given)
    linear_part(desc)
    return reg


def same_system(a, b) -> bool:
    """Return True when two registry entries describe the same system (not just one name)."""
    facts = ('name', 'inputs', 'signals', 'parameters', 'paper_inputs', 'model', 'duration')
    return (a.description.startswith('described') and b.description.startswith('described')
            and all(getattr(a, f) == getattr(b, f) for f in facts))


def described(name_or_path: str):
    """Return the entry of a description named by a shipped name or a path; None if none."""
    try:
        desc = load_system(name_or_path)
    except DescriptionError as exc:
        if str(exc).startswith('unknown system') or str(exc).endswith('file not found'):
            return None
        raise PlantConfigError(str(exc)) from None
    return entry(desc)


def shipped() -> List[object]:
    """Return the entries of the descriptions on the search path (skipping broken files)."""
    out = []
    for name in names_in(system_search_path()):
        try:
            out.append(entry(load_system(name)))
        except (DescriptionError, PlantConfigError):
            continue    # reported when the system is named (registry.get)
    return out


def make_system_plant(desc: Description, inputs=None, max_step=None) -> SystemPlant:
    """Build the plant of a parsed description (its inputs default to the description's)."""
    from ..systems import DEFAULT_MAX_STEP
    reg = entry(desc)
    step = float(max_step or DEFAULT_MAX_STEP)
    return reg.plant(reg.parameters, reg.input_signals(inputs), step)
