"""Halo fill: neighbour values and boundary ghosts against hand-computed values, on 1-3 ranks.

Each field holds a distinct value per global index, F(i, j) = 1000 i + j + 0.25.  The expected
local array (ghosts included) is built here independently of the kernels: indices inside the
domain (or wrapped, on a periodic axis) take F; indices outside a physical side take the rule
of that side, x first and then y (docs/architecture.md: corners are the y-rule applied to x-ghosts).
"""
import numpy as np
import pytest

from cipedem.testing import run_mpi

F = lambda i, j: 1000.0 * i + j + 0.25  # noqa: E731


def _rule_value(gi, n, face, lo, hi, at):
    """Spec value at global index ``gi`` of one axis; ``at(m)`` gives the value at index m
    (in range, or the kept boundary node m = n of a face field with the 'keep' rule)."""
    def beyond(kind, v, m, edge):
        return {"even": lambda: at(m), "odd": lambda: 2 * v - at(m), "copy": lambda: at(edge),
                "keep": lambda: at(edge), "value": lambda: v + 0 * at(edge)}[kind]()
    if face:
        if gi == 0 and lo[0] in ("odd", "value"):
            return lo[1] + 0 * at(0)
        if 0 <= gi < n:
            return at(gi)
        if gi < 0:
            kind, v = lo
            return beyond(kind, v, -gi, 0)
        kind, v = hi
        if gi == n:
            if kind in ("odd", "value"):
                return v + 0 * at(0)
            return at(n) if kind == "keep" else at(n - 1)
        return beyond(kind, v, 2 * n - gi, n if kind == "keep" else n - 1)
    if 0 <= gi < n:
        return at(gi)
    kind, v = lo if gi < 0 else hi
    m = -1 - gi if gi < 0 else 2 * n - 1 - gi
    return beyond(kind, v, m, 0 if gi < 0 else n - 1)


def _keeps_top(f):
    return f.loc == "y" and f.rules["top"].kind == "keep"


def expected_local(grid, f):
    """The whole local array of ``f`` (ghosts included) as the spec says it must be after halo."""
    G, nx, ny = grid.G, grid.nx, grid.ny
    (xs, _), (ys, _) = grid.own
    i = np.arange(xs - G, xs + grid.nxl + G)
    j = np.arange(ys - G, ys + grid.nyl + G)
    r = {s: (rl.kind, rl.value) for s, rl in f.rules.items()}
    jw = j % ny if grid.periodic[1] else np.clip(j, 0, ny - 1)
    if _keeps_top(f):
        jw = np.where(j == ny, ny, jw)  # the kept node row holds F(i, ny)
    # x first, on every row (rows outside a physical y side are overwritten by the y pass)
    a = np.empty((len(j), len(i)))
    for p, gi in enumerate(i):
        if grid.periodic[0]:
            a[:, p] = F(gi % nx, jw)
        else:
            a[:, p] = _rule_value(gi, nx, f.loc == "x", r["left"], r["right"], lambda m: F(m, jw))
    if not grid.periodic[1]:
        b = a.copy()
        for q, gj in enumerate(j):
            b[q, :] = _rule_value(gj, ny, f.loc == "y", r["bottom"], r["top"],
                                  lambda m: a[np.searchsorted(j, m), :])
        a = b
    return a


def halo_scene(nx=9, ny=7, periodic_x=False, proc_sizes=None):
    """Fill every kind of field and rule; return the worst deviation from the spec per field."""
    from cipedem.parallel import boundary as bc
    from cipedem.parallel.grid import Grid
    if periodic_x:
        sides = {"left": bc.Periodic(), "right": bc.Periodic(), "bottom": bc.FreeSlip(), "top": bc.Open(pressure=3.0)}
    else:
        sides = {"left": bc.NoSlip(), "right": bc.Outflow(), "bottom": bc.FreeSlip(), "top": bc.Open(pressure=3.0)}
    grid = Grid(n=(nx, ny), extent=((0.0, 1.0), (0.0, 2.0)), ghost=3, sides=sides,
                proc_sizes=tuple(proc_sizes) if proc_sizes else None)
    fields = [grid.field("u", "x", "u"), grid.field("v", "y", "v"), grid.field("p", "c", "p"),
              grid.field("s", "c", "scalar"),
              grid.field("w", "c", "scalar", rules={"bottom": bc.Rule("dirichlet", -2.0)}),
              grid.field("c", "c", "liquid", rules={"bottom": bc.Rule("value", 0.7)}),
              grid.field("vv", "y", "v", rules={"bottom": bc.Rule("value", 0.3)})]
    (xs, _), (ys, _) = grid.own
    out = {}
    for f in fields:
        ii = np.arange(xs - grid.G, xs + grid.nxl + grid.G)
        jj = np.arange(ys - grid.G, ys + grid.nyl + grid.G)
        f.a[...] = np.nan  # ghosts must all be written
        f.a[grid.interior] = F(ii[None, :], jj[:, None])[grid.interior]
        if _keeps_top(f) and grid.touches("top"):
            f.a[grid.G + grid.nyl, :] = F(ii, grid.ny)  # the open top's own unknown
    grid.halo(*fields)
    once = [f.a.copy() for f in fields]
    grid.halo(*fields)
    for f, a1 in zip(fields, once):
        exp = expected_local(grid, f)
        err = np.nanmax(np.abs(f.a - exp)) if np.isfinite(f.a).all() else np.inf
        out[f.name] = grid.max(float(err))
        out[f.name + "_idempotent"] = grid.max(float(np.max(np.abs(f.a - a1))))
    # fill_boundary: a copy of a halo'd field under other wall rules (the fluid's no-slip
    # velocities) gets the arrays a full halo would give it
    for f in fields[:2]:
        flip = {"even": bc.Rule("odd", 0.0), "odd": bc.Rule("even")}
        tangential = ("bottom", "top") if f.loc == "x" else ("left", "right")
        rules = {s: flip[r.kind] for s, r in f.rules.items() if s in tangential and r.kind in flip}
        clone = grid.field(f.name + "_w", f.loc, f.name, rules=rules)
        clone.a[...] = f.a
        grid.fill_boundary(clone)
        exp = expected_local(grid, clone)
        out[f.name + "_fill"] = grid.max(float(np.nanmax(np.abs(clone.a - exp))))
    out["nprocs"] = grid.comm.size
    return out


@pytest.mark.mpi
@pytest.mark.parametrize("nprocs,proc_sizes", [(1, None), (2, (2, 1)), (2, (1, 2)), (3, None)])
@pytest.mark.parametrize("periodic_x", [False, True])
def test_halo_matches_hand_values(nprocs, proc_sizes, periodic_x):
    r = run_mpi(nprocs, "tests.parallel.test_halo:halo_scene", periodic_x=periodic_x, proc_sizes=proc_sizes)
    assert int(r["nprocs"]) == nprocs
    for name in ("u", "v", "p", "s", "w", "c", "vv"):
        assert float(r[name]) == 0.0, f"{name}: ghost values differ from the spec by {float(r[name])}"
        assert float(r[name + "_idempotent"]) == 0.0, f"{name}: halo is not idempotent"
    for name in ("u", "v"):
        assert float(r[name + "_fill"]) == 0.0, f"{name}: fill_boundary differs from the spec"


def test_boundary_rules_per_kind():
    """The physical conditions map to the textbook ghost rules for each field kind."""
    from cipedem.parallel import boundary as bc
    assert bc.rule_for("left", bc.NoSlip(), "v", "y") == bc.Rule("odd", 0.0)
    assert bc.rule_for("left", bc.FreeSlip(), "v", "y") == bc.Rule("even")
    assert bc.rule_for("bottom", bc.FreeSlip(), "v", "y") == bc.Rule("odd", 0.0)
    assert bc.rule_for("top", bc.Open(pressure=5.0), "p", "c") == bc.Rule("odd", 5.0)
    assert bc.rule_for("right", bc.Outflow(), "u", "x") == bc.Rule("copy")
    assert bc.rule_for("top", bc.Open(), "v", "y") == bc.Rule("keep")
    assert bc.rule_for("top", bc.Open(), "u", "x") == bc.Rule("copy")
    assert bc.rule_for("left", bc.Inflow(velocity=1.0, depth=0.5), "liquid", "c").kind == "value"
    inflow = bc.Inflow(velocity=0.4, depth=0.3)
    r = bc.rule_for("left", inflow, "u", "x")
    assert r.kind == "odd" and np.allclose(r.value(np.array([0.1, 0.5])), [0.4, 0.4])
    r = bc.rule_for("left", inflow, "levelset", "c")
    assert np.allclose(r.value(np.array([0.1, 0.5])), [0.2, -0.2])


def test_inflow_profile_on_the_grid():
    """An inflow side sets u = U on the inflow face and the level set to h - y in its ghosts."""
    from cipedem.parallel import boundary as bc
    from cipedem.parallel.grid import Grid
    grid = Grid(n=(6, 10), extent=((0.0, 0.6), (0.0, 1.0)),
                sides={"left": bc.Inflow(velocity=0.5, depth=0.35), "right": bc.Outflow(), "top": bc.Open()})
    u, ls = grid.field("u", "x", "u"), grid.field("phi", "c", "levelset")
    grid.halo(u, ls)
    G = grid.G
    np.testing.assert_allclose(u.a[G:-G, G], 0.5)
    # ghost at distance k below the face: 2 (h - y) - interior mirror, interior is 0
    np.testing.assert_allclose(ls.a[G:-G, G - 1], 2 * (0.35 - grid.yc[G:-G]))


def test_bad_grid_input_names_the_parameter():
    from cipedem.parallel import boundary as bc
    from cipedem.parallel.grid import Grid
    with pytest.raises(ValueError, match="extent"):
        Grid(n=(4, 4), extent=((1.0, 0.0), (0.0, 1.0)))
    with pytest.raises(ValueError, match="Periodic"):
        Grid(n=(4, 4), sides={"left": bc.Periodic()})
    with pytest.raises(ValueError, match="depth"):
        Grid(n=(4, 4), extent=((0, 1), (0, 1)), sides={"left": bc.Inflow(velocity=1.0, depth=2.0)})
    with pytest.raises(ValueError, match="ghost"):
        Grid(n=(2, 2), ghost=3, proc_sizes=(1, 1), sides={"left": bc.Periodic(), "right": bc.Periodic()})
    with pytest.raises(ValueError, match="kind"):
        Grid(n=(4, 4)).field("q", "c", "temperature")


def reductions(values=(1.0, 2.0, 3.0)):
    from cipedem.parallel.grid import Grid
    grid = Grid(n=(12, 12))
    r = grid.comm.rank
    x = values[r % len(values)]
    return {"sum": grid.sum(x), "max": grid.max(x), "min": grid.min(x),
            "vec": grid.sum(np.array([x, 2 * x]))}


@pytest.mark.mpi
def test_reductions_three_ranks():
    r = run_mpi(3, "tests.parallel.test_halo:reductions")
    assert float(r["sum"]) == 6.0 and float(r["max"]) == 3.0 and float(r["min"]) == 1.0
    np.testing.assert_array_equal(r["vec"], [6.0, 12.0])


def accumulate_scene(proc_sizes=None, fold=False):
    """Every rank deposits F(i, j) on its whole local array; return the accumulated field."""
    from cipedem.parallel import boundary as bc
    from cipedem.parallel.grid import Grid
    grid = Grid(n=(9, 8), extent=((0.0, 1.0), (0.0, 1.0)), proc_sizes=tuple(proc_sizes) if proc_sizes else None,
                sides={"left": bc.Periodic(), "right": bc.Periodic(), "bottom": bc.NoSlip(), "top": bc.Open()})
    f = grid.field("q")
    (xs, _), (ys, _) = grid.own
    ii = np.arange(xs - grid.G, xs + grid.nxl + grid.G)
    jj = np.arange(ys - grid.G, ys + grid.nyl + grid.G)
    f.a[...] = F(ii[None, :], jj[:, None])
    deposited = grid.sum(float(f.a.sum()))
    blocks = grid.comm.allgather((xs, ys, grid.nxl, grid.nyl))
    grid.accumulate(f, fold=fold)
    return {"q": grid.gather(f), "deposited": deposited, "total": grid.sum(float(f.interior.sum())),
            "blocks": np.array(blocks)}


def _expected_accumulation(blocks, nx, ny, G, fold):
    out = np.zeros((ny, nx))
    for xs, ys, xm, ym in blocks:
        for j in range(ys - G, ys + ym + G):
            for i in range(xs - G, xs + xm + G):
                jj = j
                if j < 0 or j >= ny:
                    if not fold:
                        continue
                    jj = -1 - j if j < 0 else 2 * ny - 1 - j
                out[jj, i % nx] += F(i, j)
    return out


@pytest.mark.mpi
@pytest.mark.parametrize("nprocs,proc_sizes", [(1, None), (2, (2, 1)), (2, (1, 2)), (3, (3, 1))])
@pytest.mark.parametrize("fold", [False, True])
def test_accumulate_adds_ghost_contributions_to_owners(nprocs, proc_sizes, fold):
    r = run_mpi(nprocs, "tests.parallel.test_halo:accumulate_scene", proc_sizes=proc_sizes, fold=fold)
    exp = _expected_accumulation(r["blocks"], 9, 8, 3, fold)
    np.testing.assert_allclose(r["q"], exp, rtol=1e-14)
    if fold:  # nothing lost at the walls
        assert abs(float(r["total"]) - float(r["deposited"])) <= 1e-12 * float(r["deposited"])


def strips_against_dmda(nx=11, ny=9, periodic=(False, False), proc_sizes=None):
    """The strip exchange of :meth:`Grid.halo` against the DMDA's global-to-local scatter
    (``Grid._halo_dmda``) on random fields with -0.0 and NaN in them: bytes that differ."""
    from cipedem.parallel import boundary as bc
    from cipedem.parallel.grid import Grid
    sides = {"left": bc.NoSlip(), "right": bc.Outflow(), "bottom": bc.FreeSlip(), "top": bc.Open(pressure=3.0)}
    if periodic[0]:
        sides.update(left=bc.Periodic(), right=bc.Periodic())
    if periodic[1]:
        sides.update(bottom=bc.Periodic(), top=bc.Periodic())
    grid = Grid(n=(nx, ny), extent=((0.0, 1.0), (0.0, 2.0)), ghost=3, sides=sides,
                proc_sizes=tuple(proc_sizes) if proc_sizes else None)
    rng = np.random.default_rng(7 + grid.comm.rank)
    pairs = []
    for loc, kind in (("x", "u"), ("y", "v"), ("c", "p"), ("c", "liquid")):
        a, b = grid.field("a" + kind, loc, kind), grid.field("b" + kind, loc, kind)
        a.a[...] = rng.standard_normal(a.a.shape)
        a.a[0, 0], a.a[grid.G, grid.G] = -0.0, np.nan
        b.a[...] = a.a
        pairs.append((a, b))
    grid.halo(*[a for a, _ in pairs])
    grid._halo_dmda(*[b for _, b in pairs])
    differ = sum(int(np.count_nonzero(a.a.view(np.uint64) != b.a.view(np.uint64))) for a, b in pairs)
    return {"differ": grid.sum(float(differ)), "nprocs": grid.comm.size,
            "links": grid.sum(float(len(grid._strips.links) if grid._strips else 0))}


@pytest.mark.mpi
@pytest.mark.parametrize("nprocs,proc_sizes", [(1, None), (2, (2, 1)), (2, (1, 2)), (3, (3, 1)), (4, (2, 2))])
@pytest.mark.parametrize("periodic", [(False, False), (True, False), (True, True)])
def test_strip_exchange_is_the_dmda_scatter_bitwise(nprocs, proc_sizes, periodic):
    r = run_mpi(nprocs, "tests.parallel.test_halo:strips_against_dmda", periodic=periodic, proc_sizes=proc_sizes)
    assert int(r["nprocs"]) == nprocs
    print(f"{nprocs} ranks {proc_sizes} periodic {periodic}: {int(r['links'])} neighbour links, "
          f"{int(r['differ'])} values differ")
    assert int(r["differ"]) == 0
