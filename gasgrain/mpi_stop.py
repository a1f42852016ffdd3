"""Ending a whole MPI job from the one rank that met an error."""

from __future__ import annotations

import sys
import time


def stop_every_rank(comm, message: str, code: int) -> None:
    """Print `message` on this rank's stderr, then abort every rank with exit `code`.
    The pause lets the launcher forward the line before the abort kills the job:
    without it the message was now and then lost."""
    print(message, file=sys.stderr, flush=True)
    time.sleep(0.5)
    comm.Abort(code)
