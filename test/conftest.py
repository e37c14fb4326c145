"""Test-wide settings: deterministic hypothesis runs in CI, DDS tests only in a private netns."""

import os
import socket

from hypothesis import HealthCheck, settings
import pytest

settings.register_profile('ci', derandomize=True, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow])
if os.environ.get('CI'):
    settings.load_profile('ci')


def network_is_private() -> bool:
    """Return True when the only network interface is loopback (inside `unshare -n`)."""
    try:
        return {name for _, name in socket.if_nameindex()} <= {'lo'}
    except OSError:
        return False


def pytest_collection_modifyitems(config, items):
    """Skip DDS tests outside a loopback-only namespace, so DDS never leaves the machine."""
    if network_is_private() or os.environ.get('VS_ROS_ALLOW_DDS') == '1':
        return
    skip = pytest.mark.skip(reason='DDS test: run inside the private network namespace '
                                   '(scripts/test.sh does this)')
    for item in items:
        if 'dds' in item.keywords:
            item.add_marker(skip)


def pytest_configure(config):
    """Register the markers."""
    config.addinivalue_line('markers', 'dds: starts DDS participants (rclpy.init)')
    config.addinivalue_line('markers', 'linter: style checks')
    config.addinivalue_line('markers', 'flake8: flake8 check')
    config.addinivalue_line('markers', 'pep257: pep257 check')
