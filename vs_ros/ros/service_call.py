"""
Service calls that survive ROS 2's ``wait_for_service`` race.

``Client.wait_for_service`` returns once the client has discovered the
server's request reader and response writer; the *server* may not yet have
matched the client's response reader, and then rmw_fastrtps drops the
response (it waits ~100 ms for that match, less than discovery can take on
a loaded machine).  The request was served; the answer never arrives.  A
caller that waits once is left with "service call timed out".

:func:`call_service` therefore waits for the server, sends the request, and
when no response came within a short attempt timeout forgets that request and
sends it again (attempt timeouts 1, 2, 4, 4, … s) until a response arrives or
the overall deadline passes; then it raises :class:`ServiceCallError` naming
the service, how many requests it sent and whether the server was ever seen.
Use it only for requests that are safe to repeat (a ``Trigger`` such as
``~/teach`` or ``~/start``, parameter get/set/describe): a slow server may
serve a repeated request twice.

Spinning: with ``executor`` the call spins it here (a command-line tool);
without, another thread must be spinning the client's node (a test probe, a
node with a background executor) and this function only waits.
"""

from __future__ import annotations

import time

#: first per-request timeout (s); doubled after each unanswered request up to the maximum
FIRST_ATTEMPT_TIMEOUT = 1.0
MAX_ATTEMPT_TIMEOUT = 4.0
#: how often the server's availability is re-checked while waiting for it (s)
_POLL = 0.02


class ServiceCallError(RuntimeError):
    """A service call that got no response before its deadline (the message says which)."""

    def __init__(self, service: str, timeout: float, attempts: int, available: bool):
        self.service, self.timeout, self.attempts, self.available = (service, timeout,
                                                                     attempts, available)
        if not available:
            why = f'service {service} not available within {timeout:g} s'
        else:
            why = (f'no response from {service} within {timeout:g} s '
                   f'({attempts} request(s) sent)')
        super().__init__(why)


def _wait(done, executor, until: float) -> bool:
    """Wait until ``done()`` or the monotonic time ``until``; spin ``executor`` if given."""
    while not done():
        left = until - time.monotonic()
        if left <= 0:
            return done()
        if executor is not None:
            executor.spin_once(timeout_sec=min(left, _POLL))
        else:
            time.sleep(min(left, _POLL))     # a poll: another thread spins the node
    return True


def wait_for_server(client, timeout: float, executor=None) -> bool:
    """Return True once ``client`` sees its server (polled every 20 ms), False at ``timeout``."""
    return _wait(client.service_is_ready, executor, time.monotonic() + timeout)


def call_service(client, request, timeout: float = 30.0, executor=None,
                 first_attempt: float = FIRST_ATTEMPT_TIMEOUT):
    """
    Send ``request`` on ``client`` and return the response, re-sending it until one arrives.

    Raises :class:`ServiceCallError` when ``timeout`` seconds pass without a
    response (or without the server ever being available).
    """
    name = client.srv_name
    deadline = time.monotonic() + timeout
    attempts, attempt_timeout, available = 0, first_attempt, False
    while True:
        if not wait_for_server(client, deadline - time.monotonic(), executor):
            raise ServiceCallError(name, timeout, attempts, available)
        available = True
        fut = client.call_async(request)
        attempts += 1
        until = min(deadline, time.monotonic() + attempt_timeout)
        if _wait(fut.done, executor, until):
            exc = fut.exception()
            if exc is not None:
                raise exc
            return fut.result()
        client.remove_pending_request(fut)   # a late answer to it is dropped, not mis-paired
        fut.cancel()
        if time.monotonic() >= deadline:
            raise ServiceCallError(name, timeout, attempts, available)
        attempt_timeout = min(2.0 * attempt_timeout, MAX_ATTEMPT_TIMEOUT)
