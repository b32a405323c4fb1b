# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
rosbags, the rosbag2 reader and writer, imported in this one place: bag support is optional.

rosbags has no rosdep key a binary buildfarm resolves (only ``python3-rosbags-pip``), so
package.xml does not declare it (docs/release.md) and a package built from it may lack
it.  Without rosbags every module still imports, CSV data and the live nodes work, and the
bag features stop at their start with one line, ``bag support needs rosbags: pip install
rosbags`` (:func:`need_rosbags`; exit status 2 in the commands).  The names below are
then inert stand-ins that only let module-level constants be built.
"""

from typing import Any

from ..dependencies import MissingDependency, require

FEATURE = 'bag support'

try:
    from rosbags.interfaces import (
        Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime)
    from rosbags.rosbag2 import Reader, StoragePlugin, Writer
    from rosbags.rosbag2.enums import CompressionFormat, CompressionMode
    from rosbags.serde import SerdeError
    from rosbags.typesys import get_typestore, Stores
    AVAILABLE = True
except ImportError:
    AVAILABLE = False

    class _Absent:
        """Stands in for a rosbags class or enum: any attribute, call or item is itself."""

        def __getattr__(self, name: str) -> '_Absent':
            return self

        def __getitem__(self, key: object) -> '_Absent':
            return self

        def __call__(self, *args: Any, **kwargs: Any) -> '_Absent':
            return self

    class SerdeError(Exception):  # type: ignore[no-redef]
        """Never raised: rosbags' deserialization error, absent with rosbags."""

    def _missing(*args: Any, **kwargs: Any) -> Any:
        need_rosbags()

    Qos = QosDurability = QosHistory = QosLiveliness = QosReliability = QosTime = _Absent()
    StoragePlugin = CompressionFormat = CompressionMode = Stores = _Absent()
    Reader = Writer = get_typestore = _missing  # type: ignore[assignment]


def need_rosbags() -> None:
    """Raise :class:`MissingDependency` (one line) unless rosbags is installed."""
    if not AVAILABLE:
        require('rosbags', FEATURE)


__all__ = ['AVAILABLE', 'CompressionFormat', 'CompressionMode', 'MissingDependency',
           'Qos', 'QosDurability', 'QosHistory', 'QosLiveliness', 'QosReliability',
           'QosTime', 'Reader', 'SerdeError', 'Stores', 'StoragePlugin', 'Writer',
           'get_typestore', 'need_rosbags']
