# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The locked mode of a node: every parameter fixed at start, services switched off.

Any participant on a ROS 2 domain may call a node's parameter services and its own
services (docs/security.md).  A node started with ``lock_parameters: true`` refuses every
later ``set_parameters`` (its own, rclpy's ``use_sim_time`` too) with a reason, so nobody
can retune the law, freeze adaptation or change the gains of a running identification.
``services.<name>: false`` does not create the service ``~/<name>`` at all: it is not
advertised and cannot be called.  Both are start-up (read-only) parameters.
"""

from typing import Dict, Mapping, Tuple

from rcl_interfaces.msg import SetParametersResult

from tcs_identifier.nodes.params import ParamSpec

__all__ = ['LOCK', 'lock', 'offered', 'service_specs']

LOCK = ParamSpec('lock_parameters', False,
                 'Refuse every parameter change after start (set_parameters answers with the '
                 'reason); for robots on a shared network (docs/security.md).', read_only=True)


def service_specs(services: Mapping[str, str]) -> Tuple[ParamSpec, ...]:
    """Return ``services.<name>`` (bool, read-only, default true) for ``{name: what it does}``."""
    return tuple(ParamSpec('services.' + name, True,
                           'Offer ~/%s (%s); false = the service is not created.'
                           % (name, what), read_only=True)
                 for name, what in services.items())


def offered(values: Dict[str, object], name: str) -> bool:
    """Return True if the service ``~/<name>`` is switched on in the parameter ``values``."""
    return bool(values.get('services.' + name, True))


def lock(node) -> None:
    """
    Refuse, from now on, every change of a parameter ``node`` has declared.

    A parameter declared later (a managed node configured again) is not refused: declaring
    goes through the same callbacks, and what it declares comes from the start-up values.
    """
    where = node.get_fully_qualified_name()

    def refuse(params):
        locked = [p.name for p in params if node.has_parameter(p.name)]
        if not locked:
            return SetParametersResult(successful=True)
        return SetParametersResult(successful=False, reason=(
            'parameter %s of %s is locked: the node was started with lock_parameters true, '
            'so every parameter keeps its start value (restart the node to change it)'
            % (', '.join(repr(n) for n in locked), where)))

    node.add_on_set_parameters_callback(refuse)
