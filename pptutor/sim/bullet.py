"""One quiet way to import pybullet.

pybullet's C extension prints ``pybullet build time: ...`` straight to file
descriptor 2 when it is first imported. Inside a Jupyter kernel that text
arrives asynchronously and lands in whatever cell happens to run next, which
breaks nbval's output comparison. Every module of the course imports pybullet
through :func:`import_pybullet`, which silences descriptors 1 and 2 at the C
level for the duration of the import only.
"""
from __future__ import annotations

import contextlib
import os
import sys
from types import ModuleType
from typing import Iterator

from pptutor.checks import accepts, nonneg_int, sequence, text


@accepts("no descriptors: nothing is silenced", fds="empty")
@contextlib.contextmanager
def silenced_fds(fds: tuple[int, ...] = (1, 2)) -> Iterator[None]:
    """Redirect the OS-level file descriptors ``fds`` to /dev/null inside the block.

    Python-level ``sys.stdout``/``sys.stderr`` are flushed first so nothing
    already written is lost.
    """
    fds = tuple(nonneg_int(f"fds[{i}]", fd) for i, fd in enumerate(sequence("fds", fds)))
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except Exception:  # pragma: no cover - closed or odd streams
            pass
    saved = []
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        for fd in fds:
            try:
                saved.append((fd, os.dup(fd)))
                os.dup2(devnull, fd)
            except OSError:  # fd not open in this process
                pass
        yield
    finally:
        for fd, copy in saved:
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)


def import_pybullet() -> ModuleType:
    """Return the ``pybullet`` module, imported without its C-level banner."""
    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    with silenced_fds():
        import pybullet  # noqa: PLC0415 - the point of this helper
    return pybullet


def import_pybullet_data() -> ModuleType:
    """Return ``pybullet_data`` (URDFs shipped with pybullet, e.g. ``random_urdfs``)."""
    import_pybullet()
    import pybullet_data  # noqa: PLC0415

    return pybullet_data


def check_client(client, name: str = "client") -> int:
    """``client`` as the int id of a connected pybullet client (``TypeError``/``ValueError`` naming it)."""
    client = nonneg_int(text("name", name), client, 2**31 - 1)
    if not import_pybullet().isConnected(physicsClientId=client):
        raise ValueError(f"{name} {client} is not a connected pybullet client")
    return client


def check_body(client: int, body, name: str = "body") -> int:
    """``body`` as the int id of a body that exists in pybullet ``client``."""
    client = check_client(client)
    body = nonneg_int(text("name", name), body, 2**31 - 1)
    p = import_pybullet()
    n = p.getNumBodies(physicsClientId=client)
    if body not in {p.getBodyUniqueId(i, physicsClientId=client) for i in range(n)}:
        raise ValueError(f"{name} {body} is not a body of pybullet client {client}")
    return body


def connect_direct() -> int:
    """Open a new headless (DIRECT) physics client and return its id.

    GUI mode is never opened implicitly: without a display it kills the
    process with exit code 1 instead of raising.
    """
    p = import_pybullet()
    with silenced_fds():
        cid = p.connect(p.DIRECT)
    if cid < 0:
        raise RuntimeError("pybullet could not open a DIRECT client")
    return cid
