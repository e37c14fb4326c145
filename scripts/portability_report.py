"""
The CPU-feature variants of scripts/portability.sh and its report (issue 29).

``python scripts/portability_report.py variants``
    one line per variant, ``name|NPY_DISABLE_CPU_FEATURES|OPENBLAS_CORETYPE``:
    ``native`` (nothing disabled, OpenBLAS's own choice), then for each numpy dispatch level
    this CPU has, from the highest down, the run with that level and every level above it
    switched off (the last one is numpy's baseline), then ``openblas-<kernel>``: another
    OpenBLAS kernel this CPU can run (:func:`other_kernel`);
``python scripts/portability_report.py top``
    NPY_DISABLE_CPU_FEATURES of the variant one level below the CPU's best (CI's variant);
``python scripts/portability_report.py kernel``
    the SIMD levels numpy dispatches to and the OpenBLAS kernel(s) that run, as seen by this
    process (so a variant's environment is checked, not assumed);
``python scripts/portability_report.py compare NAME=junit.xml …``
    the tests whose outcome (passed / failed / error / skipped / absent) differs between the
    variants' junit files; exit 1 when one does.

The module imports numpy only inside the functions that need it: ``compare`` runs anywhere.
"""

from __future__ import annotations

import ctypes
import sys
import xml.etree.ElementTree as ET

#: OpenBLAS x86-64 kernels, newest first, with the CPU flags (/proc/cpuinfo) each needs
KERNELS = (('SkylakeX', ('avx512f', 'avx512vl', 'avx512bw', 'avx512dq')),
           ('Haswell', ('avx2', 'fma')), ('Sandybridge', ('avx',)),
           ('Nehalem', ('sse4_2',)), ('Prescott', ('sse3',)))
_ZEN_AS = {'Zen': 'Haswell', 'Cooperlake': 'SkylakeX', 'SapphireRapids': 'SkylakeX'}


# ----------------------------------------------------------------------------- variants
def dispatch_levels() -> tuple[list[str], list[str]]:
    """Return numpy's dispatch targets (lowest first) and those this CPU has (both names)."""
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    order = list(__cpu_dispatch__)
    return order, [f for f in order if __cpu_features__.get(f)]


def feature_variants(order: list[str], found: list[str]) -> list[tuple[str, str]]:
    """``(name, NPY_DISABLE_CPU_FEATURES)`` for each level found, highest first."""
    out = []
    for f in reversed(found):
        above = order[order.index(f):]
        off = [g for g in above if g in found]
        lower = [g for g in found if g not in off]
        out.append((f'no-{f}' if lower else 'baseline', ' '.join(off)))
    return out


def other_kernel(native: str, cpu_flags: set[str]) -> str | None:
    """Return an OpenBLAS kernel this CPU runs, one step older than ``native`` (None: none)."""
    names = [k for k, _ in KERNELS]
    native = _ZEN_AS.get(native, native)
    start = names.index(native) + 1 if native in names else 0
    for name, needs in KERNELS[start:]:
        if all(f in cpu_flags for f in needs):
            return name
    return None


def cpu_flags() -> set[str]:
    """Return the flags of /proc/cpuinfo's first processor (empty where it has none)."""
    try:
        with open('/proc/cpuinfo', encoding='utf-8') as f:
            for line in f:
                if line.startswith('flags'):
                    return set(line.split(':', 1)[1].split())
    except OSError:
        pass
    return set()


def openblas_kernels() -> dict[str, str]:
    """Return ``{library: kernel}`` of the OpenBLAS builds loaded by numpy and scipy."""
    import numpy  # noqa: F401  (loads numpy's OpenBLAS)
    try:
        import scipy.linalg  # noqa: F401  (and scipy's)
    except ImportError:
        pass
    out = {}
    try:
        with open('/proc/self/maps', encoding='utf-8') as f:
            paths = {ln.split()[-1] for ln in f if ln.count(' ') >= 5}
    except OSError:
        return out
    libs = sorted(p for p in paths if 'openblas' in p.rsplit('/', 1)[-1].lower() and '.so' in p)
    for path in libs:
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for sym in ('scipy_openblas_get_corename64_', 'scipy_openblas_get_corename',
                    'openblas_get_corename64_', 'openblas_get_corename'):
            if hasattr(lib, sym):
                fn = getattr(lib, sym)
                fn.restype = ctypes.c_char_p
                out[path.rsplit('/', 1)[-1]] = fn().decode().strip()
                break
    return out


def variants() -> list[tuple[str, str, str]]:
    """Return every variant of this machine: ``(name, disabled features, OpenBLAS kernel)``."""
    order, found = dispatch_levels()
    out = [('native', '', '')] + [(n, off, '') for n, off in feature_variants(order, found)]
    kernels = set(openblas_kernels().values())
    native = sorted(kernels)[0] if kernels else ''
    alt = other_kernel(native, cpu_flags())
    if alt:
        out.append((f'openblas-{alt}', '', alt))
    return out


# ------------------------------------------------------------------------------- report
def outcomes(junit_path: str) -> dict[str, str]:
    """Return ``{test id: outcome}`` of a junit XML file (``classname::name``)."""
    root = ET.parse(junit_path).getroot()
    out = {}
    for case in root.iter('testcase'):
        tid = f"{case.get('classname', '')}::{case.get('name', '')}"
        if case.find('failure') is not None:
            out[tid] = 'failed'
        elif case.find('error') is not None:
            out[tid] = 'error'
        elif case.find('skipped') is not None:
            out[tid] = 'skipped'
        else:
            out[tid] = 'passed'
    return out


def differences(runs: dict[str, dict[str, str]]) -> dict[str, dict[str, str]]:
    """Return ``{test id: {variant: outcome}}`` for the tests whose outcome is not the same."""
    ids = sorted(set().union(*runs.values())) if runs else []
    out = {}
    for tid in ids:
        got = {name: r.get(tid, 'absent') for name, r in runs.items()}
        if len(set(got.values())) > 1:
            out[tid] = got
    return out


def report(runs: dict[str, dict[str, str] | None]) -> tuple[str, int]:
    """
    Return the report's text and its exit code.

    ``runs``: ``{variant: outcomes}``, ``None`` for a variant that left no junit file (it
    could not run: reported, left out of the comparison).  Exit code 1 when an outcome
    depends on the variant or a variant did not run.
    """
    lost = [name for name, r in runs.items() if r is None]
    runs = {name: r for name, r in runs.items() if r is not None}
    diff = differences(runs)
    lines = [f'{name}: {len(r)} tests, '
             + ', '.join(f'{sum(v == o for v in r.values())} {o}'
                         for o in ('passed', 'failed', 'error', 'skipped')
                         if any(v == o for v in r.values()))
             for name, r in runs.items()]
    lines += [f'{name}: NO RESULT (the run left no junit file)' for name in lost]
    if not diff:
        lines.append(f'portability: no test outcome depends on the variant '
                     f'({len(runs)} variants: {", ".join(runs)})')
    else:
        lines.append(f'portability: {len(diff)} test(s) whose outcome depends on the variant:')
        for tid, got in diff.items():
            lines.append(f'  {tid}: ' + ', '.join(f'{n} {o}' for n, o in got.items()))
    return '\n'.join(lines), int(bool(diff or lost))


def main(argv: list[str]) -> int:
    """Command line: ``variants``, ``top``, ``kernel`` or ``compare NAME=junit.xml …``."""
    cmd = argv[0] if argv else ''
    if cmd == 'variants':
        for v in variants():
            print('|'.join(v))
        return 0
    if cmd == 'top':
        order, found = dispatch_levels()
        fv = feature_variants(order, found)
        print(fv[0][1] if fv else '')
        return 0
    if cmd == 'kernel':
        order, found = dispatch_levels()
        kern = ', '.join(f'{lib} {k}' for lib, k in openblas_kernels().items()) or 'unknown'
        print(f"numpy dispatch: {' '.join(found) or 'baseline only'}; OpenBLAS: {kern}")
        return 0
    if cmd == 'compare' and len(argv) > 1:
        runs = {}
        for arg in argv[1:]:
            name, _, path = arg.partition('=')
            try:
                runs[name] = outcomes(path)
            except (OSError, ET.ParseError) as e:
                print(f'portability: no junit result for {name} ({path}): {e}', file=sys.stderr)
                runs[name] = None
        text, rc = report(runs)
        print(text)
        return rc
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
