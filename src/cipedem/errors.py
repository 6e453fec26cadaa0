"""Errors a run can stop with."""


class SimulationStopped(RuntimeError):
    """A run went wrong (NaN, runaway velocity, lost volume): stop cleanly with this message.

    The driver writes the state it has, closes the output and re-raises, so the output
    written so far stays readable.
    """


class SimulationInterrupted(RuntimeError):
    """The run received SIGTERM or SIGINT: the driver wrote the last record and a checkpoint,
    closed the output and raises this (``signum``: the signal's number)."""

    def __init__(self, signum: int, message: str):
        super().__init__(message)
        self.signum = signum
