"""Progress bars (tqdm, on stderr) for the commands that run long outside a study (a study's
bar is the runner's own, :func:`wbj.experiments.study.run_study`)."""

from __future__ import annotations

from collections.abc import Callable
from types import TracebackType
from typing import Any

__all__ = ["WalkProgress"]


class WalkProgress:
    """One walk's bar, in seconds of robot time out of the gait's nominal duration: an
    ``on_sample(walker, state)`` callback of :func:`wbj.locomotion.walk.walk`, that calls
    ``then`` (another such callback, e.g. a GIF recorder) after itself.

    Used as a context manager; disabled, it only forwards to ``then``."""

    def __init__(
        self, steps: int, enabled: bool = True, then: Callable[[Any, Any], None] | None = None
    ) -> None:
        self.steps, self.enabled, self.then = steps, enabled, then
        self._bar: Any = None

    def __enter__(self) -> WalkProgress:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        exc: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        if self._bar is not None:
            self._bar.close()

    def __call__(self, walker: Any, state: Any) -> None:
        if self.enabled:
            if self._bar is None:
                from tqdm import tqdm

                total = round(self.steps * walker.gait.step_time, 1)
                self._bar = tqdm(total=total, unit="s", desc=f"walk, {self.steps} steps",
                                 bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} s robot time "
                                            "[{elapsed}<{remaining}]")  # fmt: skip
            self._bar.n = min(round(walker.t, 1), self._bar.total)
            self._bar.refresh() if self._bar.n == self._bar.total else self._bar.update(0)
        if self.then is not None:
            self.then(walker, state)
