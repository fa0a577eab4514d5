"""A worker target for tests/test_interrupts.py: reports its SIGINT handling at its first line."""

import signal


def report(queue):
    queue.put(signal.getsignal(signal.SIGINT) == signal.SIG_IGN)
