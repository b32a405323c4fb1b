# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""ament_python package setup for tcs_identifier (builds with colcon or pip)."""

from glob import glob
import os

from setuptools import find_packages, setup

package_name = 'tcs_identifier'


def _files(pattern):
    return sorted(f for f in glob(pattern) if os.path.isfile(f))


setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*', 'bench']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', _files('config/*.yaml')),
        ('share/' + package_name + '/config/models', _files('config/models/*.yaml')),
        ('share/' + package_name + '/config/examples', _files('config/examples/*.yaml')),
        ('share/' + package_name + '/config/systems', _files('config/systems/*.yaml')),
        ('share/' + package_name + '/config/dds', _files('config/dds/*.xml')),
        ('share/' + package_name + '/config/plotjuggler', _files('config/plotjuggler/*.xml')),
        ('share/' + package_name + '/config/sros2', _files('config/sros2/*.xml')),
        ('share/' + package_name + '/launch', _files('launch/*.launch.py')),
        ('share/' + package_name + '/bags', _files('bags/*.md')),
    ] + [('share/' + package_name + '/' + d.rstrip('/'), _files(d + '*'))
         for d in sorted(glob('bags/*/'))],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='tcs_identifier developers',
    maintainer_email='tcs-identifier@example.com',
    description='Online adaptive identification of two-channel and interconnected systems.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'tcs-identify = tcs_identifier.cli.identify:main',
            'tcs-simulate = tcs_identifier.cli.simulate:main',
            'tcs-demo = tcs_identifier.cli.demo:main',
            'tcs-report = tcs_identifier.cli.report:main',
            'tcs-model = tcs_identifier.cli.model:main',
            'tcs-analyze = tcs_identifier.cli.analyze:main',
            'plant_node = tcs_identifier.nodes.plant_node:main',
            'identifier_node = tcs_identifier.nodes.identifier_node:main',
            'managed_identifier_node = tcs_identifier.nodes.managed_identifier_node:main',
            'bag_player = tcs_identifier.nodes.bag_player:main',
            'recorder = tcs_identifier.nodes.recorder:main',
        ],
    },
)
