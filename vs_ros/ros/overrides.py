"""
Refuse parameter overrides a node does not declare (a typo must not pass silently).

rcl hands a node every override that matches it -- its own sections of each
``--params-file``, the wildcard ones (``/**``), ``-p name:=value`` -- and rclpy
keeps them in ``Node._parameter_overrides``; an undeclared one is silently
ignored.  :func:`check_overrides` compares them with what the node declared,
under ``ros2 run`` and ``ros2 launch`` alike (both pass ``--params-file`` /
``-p`` on the node's command line).  The rule is ``vs-ros sim``'s
(:func:`~vs_ros.core.scenarios.schema.scenario_parameters`): a key of the
node's own section (or a ``-p`` for it) must be one of its parameters; a key
of a wildcard section, shared by every node of a scenario file, must be one
some vs_ros node declares.
"""

from __future__ import annotations

from typing import Iterable, Sequence

from rclpy.node import Node

from ..core.params import flatten, ParameterError
from ..core.scenarios.schema import declared_anywhere, read_yaml, unknown_parameters


def ros_arguments(args: Sequence[str]) -> list[list[str]]:
    """Return each ``--ros-args … [--]`` block of a command line (the rcl arguments)."""
    blocks, cur = [], None
    for a in args:
        if a == '--ros-args':
            cur = []
            blocks.append(cur)
        elif a == '--' and cur is not None:
            cur = None
        elif cur is not None:
            cur.append(a)
    return blocks


def _is_own_section(section: str, node: Node) -> bool:
    """Return True for a section naming this node alone (no wildcard)."""
    name = str(section).strip('/')
    if '*' in name:
        return False
    fq = node.get_fully_qualified_name().strip('/')
    return name in (fq, node.get_name())


def own_override_names(node: Node, args: Sequence[str], shared_cli: bool = False) -> set[str]:
    """
    Return the names given to ``node`` by name: its own file sections and its ``-p``.

    ``-p name:=value`` without a node prefix is the node's own unless
    ``shared_cli`` (several nodes in one process: it goes to every one).
    """
    own: set[str] = set()
    for block in ros_arguments(args):
        for i, a in enumerate(block[:-1]):
            value = block[i + 1]
            if a == '--params-file':
                try:
                    doc = read_yaml(value)
                except (OSError, ParameterError):
                    continue            # rcl reads it too and reports what is wrong
                if not isinstance(doc, dict):
                    continue
                for section, body in doc.items():
                    if (_is_own_section(section, node) and isinstance(body, dict)
                            and isinstance(body.get('ros__parameters'), dict)):
                        own |= set(flatten(body['ros__parameters']))
            elif a in ('-p', '--param') and ':=' in value:
                name = value.split(':=', 1)[0]
                if ':' in name:
                    prefix, name = name.split(':', 1)
                    if prefix.strip('/') in (node.get_name(),
                                             node.get_fully_qualified_name().strip('/')):
                        own.add(name)
                elif not shared_cli:
                    own.add(name)
    return own


def undeclared_overrides(node: Node, own: Iterable[str]) -> list[str]:
    """Return the overrides of ``node`` it does not take, each with the closest name."""
    declared = set(node._parameters)          # noqa: SLF001 - what rclpy holds
    given = list(getattr(node, '_parameter_overrides', {}))
    own = set(own)
    mine = [n for n in given if n in own]
    shared = [n for n in given if n not in own]
    return (unknown_parameters(mine, sorted(declared))
            + unknown_parameters(shared, sorted(declared | declared_anywhere())))


#: the command line of this node process and whether it runs several nodes
#: (:func:`set_process_arguments`, called by the nodes' entry point)
_PROCESS: dict = {'args': None, 'shared_cli': False}


def set_process_arguments(args: Sequence[str] | None, shared_cli: bool = False) -> None:
    """Remember the process's command line: nodes built from now on are checked against it."""
    _PROCESS['args'] = None if args is None else list(args)
    _PROCESS['shared_cli'] = shared_cli


def check_process_overrides(node: Node) -> None:
    """:func:`check_overrides` with the process's command line, when a node entry point set it."""
    if _PROCESS['args'] is not None:
        check_overrides(node, _PROCESS['args'], _PROCESS['shared_cli'])


def check_overrides(node: Node, args: Sequence[str], shared_cli: bool = False) -> None:
    """Raise :class:`ParameterError` naming the first override ``node`` does not declare."""
    bad = undeclared_overrides(node, own_override_names(node, args, shared_cli))
    if bad:
        more = f' (and {len(bad) - 1} more: {", ".join(bad[1:])})' if len(bad) > 1 else ''
        raise ParameterError(f'{node.get_name()}: unknown parameter {bad[0]}{more}')
