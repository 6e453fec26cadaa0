"""Each pair of two owned particles computed once (``Pairs.mirror``): bitwise the same forces,
moments, histories and broken-bond count as computing every pair from both sides."""
import numpy as np
from mpi4py import MPI

from cipedem.edem import Body, DEMSolver
from cipedem.kernels.edem_forces import pair_forces
from cipedem.kernels.edem_neighbours import lead_entries
from cipedem.parallel.particles import ParticleLayer

from .scenes import granular_material


def _scene():
    """A bonded block dropped at 3 m/s onto the floor (bonds break on impact) with loose
    grains resting on it: contacts, bonds, breaking bonds and walls in one call."""
    from cipedem.edem import Material
    d = 0.002
    solid = Material(E=1.0e6, nu=0.25, density=2500.0, beta=1.05, damping_ratio=0.1,
                     friction=0.5, name="solid")
    blk = Body.rectangle(0.05, 0.0015, 0.09, 0.0215, d, solid)
    blk.v[:, 1] = -3.0
    loose = Body.granular(0.06, 0.025, 0.08, 0.04, d, granular_material(d), packing="random", seed=3)
    box = ((0.0, 0.15), (0.0, 0.1))
    layer = ParticleLayer(MPI.COMM_WORLD, np.linspace(0.0, 0.15, MPI.COMM_WORLD.size + 1), box[1])
    return DEMSolver(layer, box, [blk, loose], walls=("left", "right", "bottom"))


def _call(s, pairs):
    """pair_forces on copies of the histories and shares: (F, M, state, e_n, e_s, wall histories,
    each entry's share, broken)."""
    ps, fc = s.ps, s.forces
    P = ps.pairs
    hist = [P["state"].copy(), P["e_n"].copy(), P["e_s"].copy()]
    walls = s._walls._replace(state=ps["w_state"].copy(), e_n=ps["w_en"].copy(), e_s=ps["w_es"].copy())
    # the shares too: they carry over from the last sub-step (zero where a pair did not act)
    pairs = pairs._replace(state=hist[0], e_n=hist[1], e_s=hist[2], back=pairs.back.copy())
    F, M = np.zeros_like(fc.F), np.zeros_like(fc.M)
    broken = pair_forces(ps.n, ps["x"], ps["dx"], ps["dth"], ps["r"], ps["m"], ps["mat"], pairs,
                         fc.table, walls, s.dt_d, F, M)
    return [F, M] + hist + [walls.state, walls.e_n, walls.e_s, pairs.back[:P.m]], broken


def test_pairs_computed_once_bitwise():
    s = _scene()
    broken_seen = touching_seen = 0
    for _ in range(30):
        s.substeps(40)
        P = s.ps.pairs
        mirror = s._pairs.mirror
        # the mirror is an involution between the two rows of a pair
        q = np.nonzero(mirror >= 0)[0]
        row = np.repeat(np.arange(s.ps.n), np.diff(P.ptr))
        assert np.array_equal(mirror[mirror[q]], q)
        assert np.array_equal(s.partner[mirror[q]], row[q])
        assert np.array_equal(P["kind"][mirror[q]], P["kind"][q])
        once, b1 = _call(s, s._pairs)
        # every entry from its own side: no mirrors, every entry led by its row, own shares
        alone = np.full_like(mirror, -1)
        lead_ptr, lead = lead_entries(s.ps.n, P.ptr, s.partner, alone)
        both, b2 = _call(s, s._pairs._replace(mirror=alone, lead_ptr=lead_ptr, lead=lead))
        assert b1 == b2
        for a, b in zip(once[:-1], both[:-1]):
            assert a.tobytes() == b.tobytes()
        # the shares by value: the partner's copy of a zero share is -0.0 where its own
        # computation gives +0.0, which no sum can tell apart
        assert np.array_equal(once[-1], both[-1])
        broken_seen += b1
        touching_seen += int(np.sum((P["state"] == 1) & (P["kind"] == 0)))
    assert broken_seen > 0 and touching_seen > 0
