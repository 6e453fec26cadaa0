"""Dam break onto an elastic plate clamped on the floor: the published tip-displacement curves.

Four numerical references (no experiment exists), ``validation/elastic_plate_damb_*_x.csv``:
Bogaers et al. 2016 (quasi-Newton partitioned FEM), Idelsohn et al. 2008 (PFEM), Liu et al.
2013 (SPH), Sun et al. 2019 (MPS-DEM, the plate of bonded particles).  They peak at
45-48 mm between 0.22 and 0.26 s.
"""
from __future__ import annotations

import numpy as np

from . import table

REFERENCES = {"Bogaers 2016": "elastic_plate_damb_bogaers2016_qnls_x.csv",
              "Idelsohn 2008": "elastic_plate_damb_idelsohn2008_pfem_x.csv",
              "Liu 2013": "elastic_plate_damb_liu2013_sph_x.csv",
              "Sun 2019": "elastic_plate_damb_sun2019_mpsdem_x.csv"}


def curves(t):
    """The four references interpolated at times ``t``: array (4, len(t)) [m]."""
    out = []
    for name in REFERENCES.values():
        d = table(name)
        order = np.argsort(d["t_s"])
        out.append(np.interp(t, d["t_s"][order], d["ux_m"][order]))
    return np.array(out)


def peaks():
    """(peak displacement [m], its time [s]) of each reference."""
    res = {}
    for key, name in REFERENCES.items():
        d = table(name)
        k = int(np.argmax(d["ux_m"]))
        res[key] = (float(d["ux_m"][k]), float(d["t_s"][k]))
    return res


def distance(t, ux, window=(0.1, 0.4), samples=301):
    """RMS distance [m] of a run's tip displacement ux(t) to the references' mean over
    ``window``, and the references' own RMS spread about their mean there."""
    tc = np.linspace(window[0], min(window[1], float(np.max(t))), samples)
    ref = curves(tc)
    mean = ref.mean(axis=0)
    run = np.interp(tc, t, ux)
    return float(np.sqrt(np.mean((run - mean) ** 2))), float(np.sqrt(np.mean((ref - mean) ** 2)))
