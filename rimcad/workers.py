"""Entry points for build worker processes.

Kept free of CAD imports at module level, so the parent process of a build never loads the
kernel (a no-op rebuild stays fast, and the workers are never forked from a process that ran
OCCT, which deadlocks in its thread pool).
"""

from __future__ import annotations

import signal


def ignore_interrupt() -> None:
    """A worker's start: Ctrl-C goes to the whole process group, and the build's own process
    answers it (stops the workers, removes what they staged, says so once). A worker that
    took it too would print its own KeyboardInterrupt traceback."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def run_part(args: tuple) -> tuple[str, dict]:
    from rimcad.cad.artifact import build_part

    part, mesh, files = args
    return part.name, build_part(part, mesh, files)


def run_assembly(args: tuple) -> str:
    from rimcad.cad.assembly import write_assembly_step

    write_assembly_step(*args)
    return str(args[-1])


def run_cast(args: tuple) -> tuple[str, dict]:
    from rimcad.molds.artifact import build_cast

    geom = args[0]
    return geom.name, build_cast(*args)
