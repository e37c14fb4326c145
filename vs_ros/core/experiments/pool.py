"""
The process pool of the batch experiments (sweep, pose sensitivity): never a fork of this process.

``fork`` copies a process with all its locks but only the calling thread: a
lock another thread held at that moment (a DDS or rclpy thread, a logging or
allocator lock) stays locked in the child forever, and the pool's worker hangs
— CI saw a test worker, which had run DDS tests before, wait 7 minutes on such
a child.  ``forkserver`` forks the workers from a fresh single-threaded server
process instead (``spawn`` where there is no forkserver); the modules the jobs
need are imported once, in the server.
"""

from __future__ import annotations

import multiprocessing as mp
from typing import Sequence


def pool_context(preload: Sequence[str] = ()):
    """Return a ``forkserver`` (else ``spawn``) context, the server preloading ``preload``."""
    methods = mp.get_all_start_methods()
    ctx = mp.get_context('forkserver' if 'forkserver' in methods else 'spawn')
    if ctx.get_start_method() == 'forkserver' and preload:
        ctx.set_forkserver_preload(list(preload))
    return ctx
