"""A progress bar on stderr with an ETA and a live count of runs that did not succeed."""

from __future__ import annotations

import sys


class Progress:
    """tqdm on stderr; silent when stderr is not a terminal or when ``quiet``."""

    def __init__(self, total: int, *, label: str, quiet: bool = False, stream=None):
        from tqdm import tqdm

        stream = stream if stream is not None else sys.stderr
        disable = quiet or not (hasattr(stream, "isatty") and stream.isatty())
        self.failed = 0
        self.timeouts = 0
        self.bar = tqdm(
            total=total, desc=label, unit="run", file=stream, disable=disable, dynamic_ncols=True
        )
        self._postfix()

    def _postfix(self) -> None:
        self.bar.set_postfix(failed=self.failed, timeout=self.timeouts, refresh=False)

    def update(self, status: str) -> None:
        if status == "failed":
            self.failed += 1
        elif status == "timeout":
            self.timeouts += 1
        self._postfix()
        self.bar.update(1)

    def close(self) -> None:
        self.bar.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
