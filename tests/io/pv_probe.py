"""Open an XDMF file with one of ParaView's readers and print what it makes of it as JSON.

Run by ParaView's own interpreter (``pvpython tests/io/pv_probe.py FILE.xmf READER...``), not
by the test suite's Python: the readers are ParaView's (5.11 on Debian 12), the ones users open
files with.  For each time step the reader reports, every leaf data set is described by its
class, point and cell counts, bounds, cell types and arrays (name, components, range, and
the values themselves when the array is small).
"""
import json
import sys

from paraview import servermanager as sm
from paraview import simple


MAX_VALUES = 20000


def _arrays(data):
    out = {}
    for i in range(data.GetNumberOfArrays()):
        a = data.GetArray(i)
        if a is None:  # a non-numeric array
            continue
        comps = a.GetNumberOfComponents()
        rng = [list(a.GetRange(c)) for c in range(comps)]
        n = a.GetNumberOfTuples()
        # small arrays in full (the test compares them value by value, in VTK's order)
        values = [a.GetComponent(t, c) for t in range(n) for c in range(comps)] if n * comps <= MAX_VALUES else None
        out[a.GetName()] = {"components": comps, "tuples": n, "range": rng,
                            "type": a.GetDataTypeAsString(), "values": values}
    return out


def _leaves(obj, path="", out=None):
    out = [] if out is None else out
    if obj is None:
        return out
    if obj.IsA("vtkMultiBlockDataSet"):
        for b in range(obj.GetNumberOfBlocks()):
            name = obj.GetMetaData(b).Get(obj.NAME()) if obj.HasMetaData(b) else str(b)
            _leaves(obj.GetBlock(b), f"{path}/{name}", out)
        return out
    if obj.IsA("vtkCompositeDataSet"):
        it = obj.NewIterator()
        it.InitTraversal()
        while not it.IsDoneWithTraversal():
            _leaves(it.GetCurrentDataObject(), f"{path}/{it.GetCurrentFlatIndex()}", out)
            it.GoToNextItem()
        return out
    types = set()
    if hasattr(obj, "GetCellType"):
        for c in range(obj.GetNumberOfCells()):
            types.add(obj.GetCellType(c))
    out.append({"path": path, "class": obj.GetClassName(), "points": obj.GetNumberOfPoints(),
                "cells": obj.GetNumberOfCells(), "bounds": list(obj.GetBounds()),
                "cell_types": sorted(types),
                "dimensions": list(obj.GetDimensions()) if hasattr(obj, "GetDimensions") else None,
                "point_data": _arrays(obj.GetPointData()), "cell_data": _arrays(obj.GetCellData())})
    return out


def probe(reader_name, path):
    # XDMFReader (XDMF 2) takes FileNames, the Xdmf3 readers FileName (both lists)
    key = "FileNames" if reader_name == "XDMFReader" else "FileName"
    reader = getattr(simple, reader_name)(**{key: [path]})
    reader.UpdatePipelineInformation()
    tv = reader.TimestepValues  # a float when there is one time, a list when more, empty when none
    times = [float(tv)] if isinstance(tv, (int, float)) else [float(t) for t in tv]
    steps = []
    for t in times or [None]:
        if t is None:
            reader.UpdatePipeline()
        else:
            reader.UpdatePipeline(t)
        steps.append({"time": t, "blocks": _leaves(sm.Fetch(reader))})
    return {"reader": reader_name, "times": times, "steps": steps}


if __name__ == "__main__":
    path, readers = sys.argv[1], sys.argv[2:] or ["XDMFReader", "Xdmf3ReaderS", "Xdmf3ReaderT"]
    json.dump({r: probe(r, path) for r in readers}, sys.stdout)
