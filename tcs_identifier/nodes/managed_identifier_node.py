# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
managed_identifier_node: identifier_node as a ROS 2 managed (lifecycle) node.

The same node as :mod:`~tcs_identifier.nodes.identifier_node` (same parameters, topics,
services and diagnostics; the same code: this class only orders its set-up steps along the
lifecycle transitions):

- ``configure``: read the parameters (declared on the first configure), load the model,
  build the session and compile the kernels (the slow part, a few hundred ms);
- ``activate``: create the publishers, the ``signals`` subscription, the services
  ``~/reset``, ``~/enable_adaptation`` and ``~/save`` (those ``services.<name>`` leaves
  on) and the diagnostics timer: identification runs;
- ``deactivate``: destroy them again: no sample is taken, nothing adapts, nothing is
  published; the estimates are kept, and the next ``activate`` continues from them;
- ``cleanup``: drop the session (the estimates); the next ``configure`` reads the
  parameters again and starts from the model's initial values;
- ``shutdown``: as deactivate, from any state.

A configure that meets a bad parameter logs its one-line error and fails (the node stays
unconfigured).  With ``lock_parameters`` every parameter is locked from the end of the
first configure on (docs/security.md).  A transition the current state does not offer
(activate before configure, configure twice, activate after a failed configure, an unknown
transition id) is refused with one log line naming the state and the transitions it
offers, and the node keeps running: rclpy 7.1.6 raises an RCLError there, out of the
``~/change_state`` service callback, which ended the process with a traceback.  The
transitions are driven through the standard lifecycle services (``~/change_state``,
``~/get_state``), by
``launch_ros.actions.LifecycleNode``, or in process with ``trigger_configure()``,
``trigger_activate()`` and so on.
"""

import sys

from lifecycle_msgs.msg import Transition
from rclpy.lifecycle import LifecycleNodeMixin, LifecycleState, TransitionCallbackReturn

from tcs_identifier.nodes.identifier_node import IdentifierNode, NODE_NAME, usage
from tcs_identifier.nodes.params import ConfigError, values_of
from tcs_identifier.nodes.runtime import run_node, spin_with


class ManagedIdentifierNode(LifecycleNodeMixin, IdentifierNode):
    """identifier_node whose set-up follows the lifecycle transitions (module docstring)."""

    def __init__(self, node_name: str = NODE_NAME, *, namespace: str = '', **kwargs):
        IdentifierNode.__init__(self, node_name, namespace=namespace, **kwargs)
        LifecycleNodeMixin.__init__(self)

    def _LifecycleNodeMixin__change_state(self, transition_id: int) -> TransitionCallbackReturn:
        """
        Run a transition the current state offers; refuse any other with one log line.

        Overrides rclpy's private ``LifecycleNodeMixin.__change_state`` (name-mangled),
        which every ``trigger_*`` and the ``~/change_state`` service call.
        """
        machine = self._state_machine
        state = machine.current_state[1]
        offered = {int(t[0]): t[1] for t in machine.available_transitions}
        if int(transition_id) not in offered:
            names = {getattr(Transition, k): k[len('TRANSITION_'):].lower()
                     for k in dir(Transition) if k.startswith('TRANSITION_')}
            self.get_logger().error(
                'transition %s refused: not available in state %s (available: %s); the node '
                'keeps running' % ("'%s'" % names[transition_id] if transition_id in names
                                   else 'id %s (unknown)' % transition_id, state,
                                   ', '.join(sorted(offered.values())) or 'none'))
            return TransitionCallbackReturn.FAILURE
        return LifecycleNodeMixin._LifecycleNodeMixin__change_state(self, transition_id)

    def _setup(self):
        """Run at construction: nothing yet (configure does the set-up)."""
        self.session = None
        self.active = False
        self._announced = False

    def _apply(self, changes):
        """Check and apply parameter changes; unconfigured, configure reads them later."""
        if self.session is not None:
            super()._apply(changes)

    def _close(self):
        """Destroy what :meth:`_open` created."""
        for pub in (*self.output_publishers.values(), self._diag_pub):
            self.destroy_publisher(pub)
        for sub in self._input_subs:
            self.destroy_subscription(sub)
        for srv in self._own_services:
            self.destroy_service(srv)
        self.destroy_timer(self._diag_timer)
        self.active = False

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Load and compile the model: unconfigured -> inactive."""
        try:
            self._configure()
        except ConfigError as exc:
            self.session = None
            self.get_logger().error('configure failed: %s' % exc)
            return TransitionCallbackReturn.FAILURE
        if not self._announced:
            self._announced = True
            self._announce()
        self.get_logger().info('configured (model %s); activate to start identifying'
                               % self.ident.model.name)
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Subscribe and publish: inactive -> active."""
        self._open(values_of(self, self._names))
        self.active = True
        self.get_logger().info('active: identifying from %s' % self._sub.topic_name)
        return TransitionCallbackReturn.SUCCESS

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop taking samples, adapting and publishing: active -> inactive."""
        self._close()
        self.get_logger().info('inactive: estimates held (%d samples since reset)'
                               % self.ident.samples)
        return TransitionCallbackReturn.SUCCESS

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Drop the session and its estimates: inactive -> unconfigured."""
        self.session = None
        self.get_logger().info('cleaned up: estimates dropped')
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop everything: any state -> finalized."""
        if self.active:
            self._close()
        return TransitionCallbackReturn.SUCCESS


def main(args=None):
    """Run managed_identifier_node (unconfigured until told otherwise); return the status."""
    return run_node(args, NODE_NAME, ManagedIdentifierNode,
                    lambda node: spin_with(node, 'single'),
                    lambda: usage('managed_identifier_node'))


if __name__ == '__main__':
    sys.exit(main())
