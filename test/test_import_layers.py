"""
Imports run one way: no cycle between files or packages of vs_ros; the documented layers hold.

The graph is read from the source (AST), every ``import`` counted, function-local and
``TYPE_CHECKING`` ones included:

* a **file node** is one module (``pkg/__init__.py`` is the module ``pkg``); ``import a.b.c``
  and ``from a.b import c`` are edges to the module named (``a.b.c``, or ``a.b`` when ``c`` is
  a name, not a submodule) **and to every package on its way** (``a.b``, ``a``: importing a
  module runs its packages' ``__init__``), except the importer's own packages (already being
  imported when it runs); relative imports are resolved against the importer's package;
* a **package node** is one directory's own modules (its ``__init__.py`` and the ``.py``
  files directly in it); an edge A → B when a file directly in A has an edge to a module
  directly in B (A ≠ B).
"""

from __future__ import annotations

import ast
from pathlib import Path
import re

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = 'vs_ros'


# -- the graph ------------------------------------------------------------------------

def modules(root: Path, package: str = PACKAGE) -> dict[str, tuple[Path, bool]]:
    """Return ``{module name: (path, is_package)}`` of every ``.py`` file under ``package``."""
    out = {}
    for path in sorted((root / package).rglob('*.py')):
        parts = list(path.relative_to(root).with_suffix('').parts)
        is_pkg = parts[-1] == '__init__'
        if is_pkg:
            parts = parts[:-1]
        out['.'.join(parts)] = (path, is_pkg)
    return out


def _ancestors(name: str) -> list[str]:
    """Return ``name`` and its enclosing packages: ``a.b.c`` → ``[a.b.c, a.b, a]``."""
    parts = name.split('.')
    return ['.'.join(parts[:i]) for i in range(len(parts), 0, -1)]


def _imported(tree: ast.AST, package_of: str, known, root_pkg: str) -> set[str]:
    """Return the module names of ``known`` that the statements of ``tree`` import."""
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package_of.split('.')
                base = base[:len(base) - (node.level - 1)]
                mod = '.'.join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ''
            names = [mod] + [f'{mod}.{a.name}' for a in node.names
                             if f'{mod}.{a.name}' in known]
        else:
            continue
        for name in names:
            if name != root_pkg and not name.startswith(root_pkg + '.'):
                continue
            while name and name not in known:     # `import a.b.name_in_b` → a.b
                name = name.rpartition('.')[0]
            if name:
                found.add(name)
    return found


def file_graph(root: Path = ROOT, package: str = PACKAGE) -> dict[str, set[str]]:
    """Return ``{module: modules it imports}`` (see the module doc)."""
    mods = modules(root, package)
    graph = {}
    for name, (path, is_pkg) in mods.items():
        pkg = name if is_pkg else name.rpartition('.')[0]
        own = set(_ancestors(name))
        tree = ast.parse(path.read_text(encoding='utf-8'), str(path))
        targets = set()
        for m in _imported(tree, pkg, mods, package):
            targets.update(a for a in _ancestors(m) if a not in own)
        graph[name] = targets
    return graph


def package_of(module: str, is_pkg: bool) -> str:
    """Return the package (directory) a module file sits directly in."""
    return module if is_pkg else module.rpartition('.')[0]


def package_graph(root: Path = ROOT, package: str = PACKAGE) -> dict[str, set[str]]:
    """Return ``{package: packages its own files import}`` (see the module doc)."""
    mods = modules(root, package)
    graph: dict[str, set[str]] = {package_of(m, p): set() for m, (_, p) in mods.items()}
    for a, targets in file_graph(root, package).items():
        pa = package_of(a, mods[a][1])
        for b in targets:
            pb = package_of(b, mods[b][1])
            if pa != pb:
                graph[pa].add(pb)
    return graph


# -- cycles ---------------------------------------------------------------------------

def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """Return one cycle ``[a, b, …, a]`` of ``graph`` (a self-loop counts), or None."""
    WHITE, GREY, BLACK = 0, 1, 2
    colour = {n: WHITE for n in graph}
    for targets in graph.values():
        for t in targets:
            colour.setdefault(t, WHITE)
    for start in sorted(colour):
        if colour[start] != WHITE:
            continue
        path = [start]
        stack = [iter(sorted(graph.get(start, ())))]
        colour[start] = GREY
        while stack:
            nxt = next(stack[-1], None)
            if nxt is None:
                colour[path.pop()] = BLACK
                stack.pop()
            elif colour[nxt] == GREY:
                return path[path.index(nxt):] + [nxt]
            elif colour[nxt] == WHITE:
                colour[nxt] = GREY
                path.append(nxt)
                stack.append(iter(sorted(graph.get(nxt, ()))))
    return None


def test_the_cycle_finder_finds_a_cycle_and_only_a_cycle():
    assert find_cycle({'a': {'b'}, 'b': {'c'}, 'c': set()}) is None
    assert find_cycle({'a': {'b', 'c'}, 'b': {'c'}, 'c': set()}) is None     # a diamond
    assert find_cycle({'a': {'b'}, 'b': {'c'}, 'c': {'a'}}) == ['a', 'b', 'c', 'a']
    assert find_cycle({'x': {'a'}, 'a': {'b'}, 'b': {'a'}}) == ['a', 'b', 'a']
    assert find_cycle({'a': {'a'}}) == ['a', 'a']
    assert find_cycle({'a': {'b'}, 'b': {'c'}}) is None                       # c: no entry


def _write(root: Path, files: dict[str, str]) -> None:
    for rel, text in files.items():
        p = root / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)


def test_the_graphs_count_local_relative_and_package_imports(tmp_path):
    """A tiny package: every import form makes its edge, and the cycles are found."""
    _write(tmp_path, {
        'pk/__init__.py': '',
        'pk/low/__init__.py': 'from .a import A\n',
        'pk/low/a.py': 'A = 1\n',
        'pk/low/b.py': 'def f():\n    from ..high import c\n',       # local, relative
        'pk/high/__init__.py': '',
        'pk/high/c.py': 'from pk.low import a\n',
        'pk/mid/__init__.py': '',
        'pk/mid/d.py': 'from . import e\nimport pk.low.a\n',
        'pk/mid/e.py': 'from pk.mid import d\n',                         # d <-> e
    })
    files = file_graph(tmp_path, 'pk')
    assert files['pk.low.b'] == {'pk.high', 'pk.high.c'}
    assert files['pk.high.c'] == {'pk.low', 'pk.low.a'}        # `from pkg import module`
    assert files['pk.mid.d'] == {'pk.mid.e', 'pk.low', 'pk.low.a'}
    assert files['pk.low'] == {'pk.low.a'}
    assert find_cycle(files) == ['pk.mid.d', 'pk.mid.e', 'pk.mid.d']
    packages = package_graph(tmp_path, 'pk')
    assert packages['pk.low'] == {'pk.high'} and packages['pk.high'] == {'pk.low'}
    assert find_cycle(packages) == ['pk.high', 'pk.low', 'pk.high']


def test_no_import_cycle_between_files():
    cycle = find_cycle(file_graph())
    assert cycle is None, 'import cycle between files: ' + ' -> '.join(cycle)


def test_no_import_cycle_between_packages():
    cycle = find_cycle(package_graph())
    assert cycle is None, 'import cycle between packages: ' + ' -> '.join(cycle)


# -- the layers -------------------------------------------------------------------------

def declared_layers(text: str, package: str = PACKAGE) -> list[list[str]]:
    """
    Return the layers of the ``## Layers`` section, ground first: ``[[package, …], …]``.

    Each numbered item is a layer; its backticked paths outside parentheses
    (``core/geometry``, ``vs_ros``) are its packages (``vs_ros.core.geometry``).
    ``core/kinds/*`` stands for every package directly under ``core/kinds`` that
    no other layer names.
    """
    section = text.split('\n## Layers', 1)[1].split('\n## ', 1)[0]
    layers = []
    for line in section.splitlines():
        if not re.match(r'^\d+\. ', line):
            continue
        names = re.findall(r'`([a-z_/*]+)/?`', re.sub(r'\([^()]*\)', '', line))
        layers.append([package if n == package else f'{package}.' + n.replace('/', '.')
                       for n in names])
    return layers


def layer_index(layers: list[list[str]], packages) -> dict[str, int]:
    """Return ``{package: its layer}``; ValueError naming any package no layer lists."""
    index = {}
    for i, layer in enumerate(layers):
        for name in layer:
            if not name.endswith('.*'):
                index[name] = i
    for i, layer in enumerate(layers):
        for name in layer:
            if name.endswith('.*'):
                parent = name[:-2]
                for p in packages:
                    if p.rpartition('.')[0] == parent and p not in index:
                        index[p] = i
    missing = sorted(set(packages) - set(index))
    if missing:
        raise ValueError(f'packages in no layer of docs/ARCHITECTURE.md: {missing}')
    return index


def upward_imports(graph: dict[str, set[str]], index: dict[str, int]) -> list[str]:
    """Return ``'a (layer i) -> b (layer j)'`` for every import of a higher layer."""
    return [f'{a} (layer {index[a] + 1}) -> {b} (layer {index[b] + 1})'
            for a in sorted(graph) for b in sorted(graph[a]) if index[b] > index[a]]


def test_the_layer_check_catches_an_upward_import():
    layers = declared_layers('# x\n## Layers\n1. `core/geometry` (`not_this`)\n2. '
                             '`core/kinds/*`, `core/kinds`\n3. `nodes`\n## Next\n4. `bag`\n')
    assert layers == [['vs_ros.core.geometry'], ['vs_ros.core.kinds.*', 'vs_ros.core.kinds'],
                      ['vs_ros.nodes']]
    pkgs = ['vs_ros.core.geometry', 'vs_ros.core.kinds', 'vs_ros.core.kinds.points',
            'vs_ros.nodes']
    index = layer_index(layers, pkgs)
    assert index['vs_ros.core.kinds.points'] == 1
    good = {'vs_ros.nodes': {'vs_ros.core.kinds'}, 'vs_ros.core.kinds': {'vs_ros.core.geometry'}}
    assert upward_imports(good, index) == []
    bad = {'vs_ros.core.geometry': {'vs_ros.nodes'}}
    assert upward_imports(bad, index) == ['vs_ros.core.geometry (layer 1) -> vs_ros.nodes '
                                          '(layer 3)']
    with pytest.raises(ValueError, match='vs_ros.bag'):
        layer_index(layers, pkgs + ['vs_ros.bag'])


def test_every_package_imports_only_its_own_layer_and_those_below():
    """docs/ARCHITECTURE.md ## Layers: a package may import its layer's and lower layers'."""
    graph = package_graph()
    layers = declared_layers((ROOT / 'docs' / 'ARCHITECTURE.md').read_text(encoding='utf-8'))
    index = layer_index(layers, graph)
    unknown = [n for layer in layers for n in layer
               if not n.endswith('.*') and n not in graph]
    assert not unknown, f'docs/ARCHITECTURE.md lists packages that do not exist: {unknown}'
    up = upward_imports(graph, index)
    assert not up, 'imports against the layers of docs/ARCHITECTURE.md:\n' + '\n'.join(up)
