"""call_service: a lost response is re-requested; a missing server or answer names the service."""

import threading

import pytest
from rclpy.task import Future

from vs_ros.ros.service_call import call_service, ServiceCallError


class FakeClient:
    """A client whose server appears after ``ready_after`` checks and drops ``lost`` answers."""

    srv_name = '/controller/teach'

    def __init__(self, ready_after=0, lost=0, answer=True, in_thread=False):
        self.checks, self.ready_after, self.lost, self.answer = 0, ready_after, lost, answer
        self.in_thread = in_thread
        self.requests, self.pending, self.removed = [], [], []

    def service_is_ready(self):
        self.checks += 1
        return self.checks > self.ready_after

    def call_async(self, request):
        fut = Future()
        self.requests.append(request)
        self.pending.append(fut)
        if self.answer and len(self.requests) > self.lost:
            if self.in_thread:      # answered by "the spinning thread"
                threading.Timer(0.01, fut.set_result, [('response', request)]).start()
            else:
                fut.set_result(('response', request))
        return fut

    def remove_pending_request(self, fut):
        self.pending.remove(fut)
        self.removed.append(fut)


def test_a_lost_response_is_requested_again_and_the_stale_request_forgotten():
    c = FakeClient(lost=2, in_thread=True)
    res = call_service(c, 'req', timeout=10.0, first_attempt=0.05)
    assert res == ('response', 'req')
    assert c.requests == ['req'] * 3
    assert len(c.removed) == 2 and all(f.cancelled() for f in c.removed)


def test_waits_for_the_server_before_the_first_request():
    c = FakeClient(ready_after=5)
    assert call_service(c, 'req', timeout=10.0) == ('response', 'req')
    assert c.checks > 5 and c.requests == ['req']


def test_a_server_that_never_appears_is_named_in_the_error():
    c = FakeClient(ready_after=10 ** 9)
    with pytest.raises(ServiceCallError, match='/controller/teach not available') as err:
        call_service(c, 'req', timeout=0.2)
    assert err.value.attempts == 0 and not err.value.available and c.requests == []


def test_a_server_that_never_answers_is_named_with_the_requests_sent():
    c = FakeClient(answer=False)
    with pytest.raises(ServiceCallError,
                       match=r'no response from /controller/teach .*request\(s\) sent') as err:
        call_service(c, 'req', timeout=0.5, first_attempt=0.05)
    assert err.value.available and err.value.attempts == len(c.requests) >= 2
    assert c.pending == []          # every unanswered request forgotten


def test_with_an_executor_the_call_spins_it_until_the_answer():
    c = FakeClient(lost=1, answer=False)
    spun = []

    class Executor:

        def spin_once(self, timeout_sec):
            spun.append(timeout_sec)
            if len(c.requests) > c.lost and not c.pending[-1].done():
                c.pending[-1].set_result('answered while spinning')
    assert call_service(c, 'req', timeout=10.0, executor=Executor(),
                        first_attempt=0.05) == 'answered while spinning'
    assert len(c.requests) == 2 and spun and max(spun) <= 0.05


def test_an_exception_of_the_future_is_raised():
    c = FakeClient(answer=False)

    def call_async(request):
        fut = Future()
        fut.set_exception(RuntimeError('server crashed'))
        return fut
    c.call_async = call_async
    with pytest.raises(RuntimeError, match='server crashed'):
        call_service(c, 'req', timeout=1.0)
