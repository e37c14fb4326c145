"""A Ctrl-C that lands inside rclpy's message conversion still stops ``vs-ros run`` cleanly."""

import signal

import pytest

from vs_ros import launcher


class _Raises:
    """An executor whose spin_once fails as rclpy's take_message does when interrupted."""

    def spin_once(self, timeout_sec=None):
        raise RuntimeError("Unable to convert call argument '0' to Python object")


def test_a_conversion_error_after_a_signal_is_the_interrupt(monkeypatch):
    monkeypatch.setattr(launcher, '_interrupted', signal.SIGINT)
    with pytest.raises(KeyboardInterrupt, match='SIGINT'):
        launcher._spin_once(_Raises())


def test_a_conversion_error_without_a_signal_is_an_error(monkeypatch):
    monkeypatch.setattr(launcher, '_interrupted', None)
    with pytest.raises(RuntimeError, match='Unable to convert'):
        launcher._spin_once(_Raises())


def test_the_handler_records_the_signal_and_interrupts(monkeypatch):
    monkeypatch.setattr(launcher, '_interrupted', None)
    with pytest.raises(KeyboardInterrupt):
        launcher._interrupt(signal.SIGTERM, None)
    assert launcher._interrupted is signal.SIGTERM
