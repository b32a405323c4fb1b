# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""Helpers shared by the tests of the commands: a JSON run and a PointStamped sample."""

import json

from tcs_identifier.cli import identify
from tcs_identifier.data.jointstate import split_ns, typestore

POINT = 'geometry_msgs/msg/PointStamped'


def identify_json(capsys, *argv):
    """Run ``tcs-identify ARGV --json --quiet --no-noise-check``; return its object."""
    rc = identify.main([str(a) for a in argv] + ['--json', '--quiet', '--no-noise-check'])
    out = capsys.readouterr()
    assert rc == 0, out.err
    return json.loads(out.out)


def point_raw(stamp, x, y):
    """Return the CDR bytes of a geometry_msgs/PointStamped at ``stamp`` (ns), frame 'meas'."""
    types = typestore().types
    sec, nsec = split_ns(int(stamp))
    msg = types[POINT](header=types['std_msgs/msg/Header'](
        stamp=types['builtin_interfaces/msg/Time'](sec=int(sec), nanosec=int(nsec)),
        frame_id='meas'), point=types['geometry_msgs/msg/Point'](x=float(x), y=float(y), z=0.0))
    return bytes(typestore().serialize_cdr(msg, POINT))
