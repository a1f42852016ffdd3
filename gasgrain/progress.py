"""A progress bar for long runs: simulated time done, ETA, particle-steps per second."""

from __future__ import annotations

import sys
import time

from tqdm import tqdm


class Progress:
    """total: simulated seconds of all runs together. Workers send (seconds,
    particle_steps) increments through a queue; follow(queue) applies them until it
    receives None."""

    def __init__(self, total: float, label: str) -> None:
        self._bar = tqdm(total=total, desc=label, unit="sim s", file=sys.stderr,
                         bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.2f}/{total:.2f} "
                                    "sim s [{elapsed}<{remaining}{postfix}]",
                         mininterval=2.0)
        self._t0 = time.perf_counter()
        self._steps = 0

    def add(self, seconds: float, particle_steps: int) -> None:
        self._steps += particle_steps
        rate = self._steps / max(time.perf_counter() - self._t0, 1e-9)
        self._bar.set_postfix_str(f"{rate:.3g} particle-steps/s", refresh=False)
        # whole DEM steps make a run a hair longer than its nominal duration
        self._bar.update(min(seconds, self._bar.total - self._bar.n))

    def follow(self, queue) -> None:
        while (item := queue.get()) is not None:
            self.add(*item)

    def close(self) -> None:
        self._bar.close()
