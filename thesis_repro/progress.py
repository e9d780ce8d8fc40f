"""Progress lines for long work: elapsed time and an estimate of the time left."""
import sys
import time


def clock(seconds):
    """`75.3` -> `'1m15s'`; `4000` -> `'1h06m'`."""
    seconds = int(round(seconds))
    if seconds >= 3600:
        return "%dh%02dm" % (seconds // 3600, seconds % 3600 // 60)
    if seconds >= 60:
        return "%dm%02ds" % (seconds // 60, seconds % 60)
    return "%ds" % seconds


def time_left(started, done, total):
    """`'12s, ~1m40s left'`: elapsed since `started` and a linear estimate for `total`."""
    elapsed = time.time() - started
    if done <= 0:
        return clock(elapsed)
    return "%s, ~%s left" % (clock(elapsed), clock(elapsed / done * (total - done)))


class Progress(object):
    """Prints a line with the time since the run began; long work calls it often."""

    def __init__(self, start=None, stream=None):
        self.start = time.time() if start is None else start
        self._stream = stream

    def __call__(self, message):
        stream = self._stream or sys.stdout
        stream.write("[%5.0fs] %s\n" % (time.time() - self.start, message))
        stream.flush()
