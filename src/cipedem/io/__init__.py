"""Parallel HDF5 output with an XDMF index, and checkpoints (collective MPI-IO)."""
from .hdf5 import Writer, read_checkpoint, write_checkpoint

__all__ = ["Writer", "write_checkpoint", "read_checkpoint"]
