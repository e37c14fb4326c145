"""One robot obeys one controller: the publisher check of an input topic (no DDS)."""

from types import SimpleNamespace

from vs_ros.ros.authority import SinglePublisher, UNKNOWN


class FakeGraph:
    """The two graph queries SinglePublisher makes, from a list of (namespace, name)."""

    def __init__(self, publishers):
        self.pubs = list(publishers)

    def resolve_topic_name(self, topic):
        return '/run/' + topic

    def count_publishers(self, topic):
        assert topic == '/run/cmd_twist'
        return len(self.pubs)

    def get_publishers_info_by_topic(self, topic):
        return [SimpleNamespace(node_namespace=ns, node_name=n) for ns, n in self.pubs]


def test_one_publisher_is_obeyed_and_two_are_a_conflict_naming_both():
    g = FakeGraph([('/run', 'controller')])
    check = SinglePublisher(g, 'cmd_twist')
    assert check.conflict(allowed=False) is None
    g.pubs.append(('/', 'rogue'))
    err = check.conflict(allowed=False)
    assert err is not None and '2 publishers on /run/cmd_twist' in err
    assert '/run/controller' in err and '/rogue' in err
    assert check.conflict(allowed=True) is None        # allow_multiple_publishers
    g.pubs.pop()
    assert check.conflict(allowed=False) is None       # back to one: obeyed again


def test_names_not_yet_discovered_are_looked_up_again():
    g = FakeGraph([('/run', 'controller'), ('/', UNKNOWN)])
    check = SinglePublisher(g, 'cmd_twist')
    assert UNKNOWN in check.conflict(allowed=False)
    g.pubs[1] = ('/', 'rogue')
    check._looked_up -= 1.0                              # half a second later
    assert '/rogue' in check.conflict(allowed=False)
