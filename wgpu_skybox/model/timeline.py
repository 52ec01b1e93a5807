"""The time base: seconds from frame numbers, checks on times, and the window's clock."""

from __future__ import annotations

from ..runtime.arguments import check_integer, check_number

FRAMES_PER_SECOND = 60
MAX_TIME = 1e9  # seconds (~32 years): float64 still resolves microseconds there
MAX_FRAME = 2**31 - 1


def check_time(time: float) -> float:
    """Return ``time`` as a float, or raise ValueError when it is not a usable time."""
    return check_number(time, "time (seconds)", 0.0, MAX_TIME)


def frame_time(frame: int) -> float:
    """The seed's time base: frame N shows t = N / 60 s."""
    return check_integer(frame, "frame", 0, MAX_FRAME) / FRAMES_PER_SECOND


class FrameClock:
    """The animation clock of the window: frames / 60 by default, or the wall clock.

    The frame clock counts whole frames and divides once, so frame 2**31 - 1 shows
    exactly the same time as ``snapshot --frame 2147483647``; adding 1/60 in
    float32 would stall after about 3 days (at 2**24 / 60 s).
    """

    def __init__(self, realtime: bool = False, wallclock=None):
        import time as _time

        self.realtime = realtime
        self.frames = 0
        self.paused = False
        self._now = wallclock or _time.perf_counter
        self._start = self._now()
        self._paused_total = 0.0
        self._paused_at = None
        self._offset = 0.0  # where seek() put the frames' count to start (exact at 0)

    def seconds(self) -> float:
        """The time the next frame shows."""
        if self.realtime:
            now = self._paused_at if self._paused_at is not None else self._now()
            return now - self._start - self._paused_total
        return self._offset + self.frames / FRAMES_PER_SECOND

    def seek(self, seconds: float) -> None:
        """Show ``seconds`` next (paused or not), and run on from there."""
        seconds = check_time(seconds)
        if self.realtime:
            now = self._paused_at if self._paused_at is not None else self._now()
            self._start, self._paused_total = now - seconds, 0.0
        else:
            self._offset, self.frames = seconds, 0

    def advance(self) -> None:
        """Count one drawn frame (unless paused)."""
        if not self.paused:
            self.frames += 1

    def toggle_pause(self) -> None:
        """Pause or resume; paused wall-clock time is not counted."""
        self.paused = not self.paused
        if self.paused:
            self._paused_at = self._now()
        else:
            self._paused_total += self._now() - self._paused_at
            self._paused_at = None
