# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
From a declared system structure to its identification model and its simulation.

``description`` reads a system description (docs/systems.md), ``representation`` derives
the noncanonical identification representations (13), (17) with the filters (35) and the
map back to the physical parameters, ``writer`` writes them as an ordinary model file
(docs/models.md), ``plant`` simulates the described system.  No rclpy here.
"""
