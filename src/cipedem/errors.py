"""Errors a run can stop with."""


class SimulationStopped(RuntimeError):
    """A run went wrong (NaN, runaway velocity, lost volume): stop cleanly with this message.

    The driver writes the state it has, closes the output and re-raises, so the output
    written so far stays readable.
    """
