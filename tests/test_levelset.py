"""Free-surface detection, level set and free-surface length [physics.md §7]."""
import functools
import math

import numpy as np
import pytest
import xarray as xr

from rhodsph import levelset as ls
from rhodsph.cases import ring_disc


# ---------------------------------------------------------------------------------------------
# particle clouds
# ---------------------------------------------------------------------------------------------
def lattice(dx, inside, half):
    """Cartesian lattice x = (i + 1/2) dx over [-half, half]^2, kept where inside(x, y)."""
    i = np.arange(-int(half / dx) - 2, int(half / dx) + 2)
    X, Y = np.meshgrid((i + 0.5) * dx, (i + 0.5) * dx)
    k = inside(X, Y)
    return X[k], Y[k]


def ring(N):
    x, y, dx = ring_disc(N)
    return x, y, math.pi / x.size, dx


def cartesian_disc(N):
    dx = 1.0 / N
    x, y = lattice(dx, lambda X, Y: X * X + Y * Y < 1.0, 1.0)
    return x, y, dx * dx, dx


@functools.lru_cache(maxsize=None)
def measured(kind, N):
    x, y, vol, dx = {"ring": ring, "cartesian": cartesian_disc}[kind](N)
    return ls.measure(x, y, vol, dx)


def rel(a, b):
    return a / b - 1.0


# ---------------------------------------------------------------------------------------------
# free-surface detection
# ---------------------------------------------------------------------------------------------
def test_ring_disc_detection_outer_ring_only():
    x, y, vol, dx = ring(40)
    r = np.hypot(x, y)
    outer = r > 1.0 - dx           # the outer ring sits at R - dx/2
    deep = r < 1.0 - 3.0 * dx
    flag = ls.free_surface(x, y, vol, dx)
    assert flag.dtype == np.bool_ and flag.shape == x.shape
    assert np.count_nonzero(flag[outer]) == np.count_nonzero(outer) == 248
    assert np.count_nonzero(flag[deep]) == 0


def test_jittered_ring_disc_detection_at_most_one_percent_wrong():
    # truth from the rings: the outer ring is surface, every other ring interior
    x, y, vol, dx = ring(40)
    outer = np.hypot(x, y) > 1.0 - dx
    rng = np.random.default_rng(7)
    xj = x + rng.uniform(-0.1, 0.1, x.size) * dx
    yj = y + rng.uniform(-0.1, 0.1, x.size) * dx
    flag = ls.free_surface(xj, yj, vol, dx)
    assert np.count_nonzero(flag != outer) / x.size <= 0.01


def test_isolated_particle_is_surface():
    x, y, vol, dx = ring(10)
    x = np.append(x, 3.0)
    y = np.append(y, 0.0)
    assert ls.free_surface(x, y, vol, dx)[-1]


# ---------------------------------------------------------------------------------------------
# perimeters
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", ["ring", "cartesian"])
def test_disc_perimeter_within_half_percent_at_N40(kind):
    m = measured(kind, 40)
    assert m["n_drops"] == 1
    assert abs(rel(m["L_F"], 2 * math.pi)) < 0.005
    assert abs(rel(m["L_shepard"], 2 * math.pi)) < 0.005


def test_ring_disc_perimeter_error_falls_with_resolution():
    # the level set reaches its floor (|error| ~ 1e-6) by N = 40: the tangent-line and mean-line
    # curvature biases cancel; the Shepard contour converges like 1/N^2
    lev = [abs(rel(measured("ring", N)["L_F"], 2 * math.pi)) for N in (20, 40, 80)]
    she = [abs(rel(measured("ring", N)["L_shepard"], 2 * math.pi)) for N in (20, 40, 80)]
    assert lev[0] > lev[1] and max(lev) < 1e-4
    assert she[0] > 3 * she[1] > 9 * she[2]


@pytest.mark.parametrize("kind", ["ring", "cartesian"])
@pytest.mark.parametrize("N", [20, 40, 80])
def test_levelset_and_shepard_agree_on_discs(kind, N):
    m = measured(kind, N)
    assert abs(rel(m["L_F"], m["L_shepard"])) < 0.01
    assert abs(rel(m["L_F"], 2 * math.pi)) < 0.01


def test_ellipse_of_aspect_two():
    a, b, dx = 1.0, 0.5, 1.0 / 40
    x, y = lattice(dx, lambda X, Y: (X / a) ** 2 + (Y / b) ** 2 < 1.0, 1.1)
    ramanujan = math.pi * (3 * (a + b) - math.sqrt((3 * a + b) * (a + 3 * b)))
    m = ls.measure(x, y, dx * dx, dx)
    assert m["n_drops"] == 1
    assert abs(rel(m["L_F"], ramanujan)) < 0.005
    assert abs(rel(m["L_F"], m["L_shepard"])) < 0.01


def test_two_separate_discs():
    x1, y1, vol, dx = ring(20)
    m1 = measured("ring", 20)
    m = ls.measure(np.r_[x1 - 1.5, x1 + 1.5], np.r_[y1, y1 + 0.2], vol, dx)
    assert m["n_drops"] == 2 and m["n_drops_shepard"] == 2
    assert abs(rel(m["L_F"], 2 * m1["L_F"])) < 1e-3
    assert abs(rel(m["L_F"], 4 * math.pi)) < 0.005
    assert abs(rel(m["L_F"], m["L_shepard"])) < 0.01


def test_dumbbell_with_a_neck_two_dx_wide_is_one_contour():
    dx, r = 1.0 / 40, 0.5
    x, y = lattice(dx, lambda X, Y: ((X + 1) ** 2 + Y ** 2 < r * r) | ((X - 1) ** 2 + Y ** 2 < r * r)
                   | ((abs(Y) < dx) & (abs(X) < 1.0)), 1.6)
    arcs = 2 * (2 * math.pi * r - 2 * r * math.asin(dx / r))
    neck = 2 * (2.0 - 2.0 * math.sqrt(r * r - dx * dx))
    m = ls.measure(x, y, dx * dx, dx)
    assert m["n_drops"] == 1 and m["n_contours"] == 1
    assert abs(rel(m["L_F"], arcs + neck)) < 0.01
    assert abs(rel(m["L_F"], m["L_shepard"])) < 0.01


def test_annulus_hole_is_a_contour_but_not_a_drop():
    x, y, vol, dx = ring(20)
    keep = np.hypot(x, y) > 0.5     # rings at (k + 1/2) dx: the hole's edge is at r = 0.5
    m = ls.measure(x[keep], y[keep], vol, dx)
    assert m["n_drops"] == 1 and m["n_contours"] == 2
    assert abs(rel(m["L_F"], 3 * math.pi)) < 0.005


def test_pinholes_are_left_out_of_the_length():
    # a phi field on a mesh of dx/2: a disc of radius 1 with three holes cut in it, one of a
    # quarter particle area (a pinhole, as the level set leaves just inside strongly curved,
    # disordered faces), a sliver of more than one particle's area but 0.2 dx wide (as between
    # two rows of a disordered face) and one of 12 dx^2 (a void the particles resolve)
    dx = 0.05
    hm = 0.5 * dx
    g = np.arange(-1.3, 1.3 + 1e-9, hm)
    X, Y = np.meshgrid(g, g)
    r_pin = 0.5 * dx / math.sqrt(math.pi)          # area dx^2/4
    r_void = dx * math.sqrt(12 / math.pi)          # area 12 dx^2
    y_row = g[np.argmin(np.abs(g + 0.5))]          # the sliver centred on a mesh row
    half_len, half_width = 3.0 * dx + 0.25 * hm, 0.1 * dx
    phi = 1.0 - np.hypot(X, Y)
    phi = np.minimum(phi, np.hypot(X - 0.5, Y) - r_pin)
    phi = np.minimum(phi, np.hypot(X + 0.4, Y - 0.2) - r_void)
    phi = np.minimum(phi, np.maximum(np.abs(X) - half_len, np.abs(Y - y_row) - half_width))
    pieces, _ = ls.contours(phi, 0.0, hm, (g[0], g[0]))
    assert len(pieces) == 4
    sliver = [p for p in pieces if not p[2] and dx * dx < p[3] < 2 * dx * dx]
    assert len(sliver) == 1
    _, l_sliver, _, a_sliver = sliver[0]
    assert a_sliver > ls.PINHOLE_AREA * dx * dx and 2 * a_sliver / l_sliver < 0.25 * dx
    L, n_drops, n_frag, L_drops, n_pin = ls._summary(pieces, 10 * dx * dx, ls.PINHOLE_AREA * dx * dx,
                                                     ls.PINHOLE_WIDTH * dx)
    assert n_pin == 2 and n_drops == 1 and n_frag == 0
    assert L == pytest.approx(2 * math.pi * (1 + r_void), rel=0.01)
    assert L == L_drops
    L_area_only, *_ = ls._summary(pieces, 10 * dx * dx, ls.PINHOLE_AREA * dx * dx)
    assert L_area_only - L == pytest.approx(l_sliver)  # the width bound is what leaves the sliver out
    L_all, *_ = ls._summary(pieces)
    assert L_all - L_area_only == pytest.approx(2 * math.pi * r_pin, rel=0.3)


def test_surface_length_methods_on_a_circle():
    x, y, vol, dx = ring(20)
    assert ls.surface_length(x, y, dx, vol) == pytest.approx(2 * math.pi, rel=0.005)
    assert ls.surface_length(x, y, dx, vol, method="shepard") == pytest.approx(2 * math.pi, rel=0.01)
    # vol defaults to dx^2 (pi/n differs from dx^2 by 0.2 % here)
    assert ls.surface_length(x, y, dx) == pytest.approx(2 * math.pi, rel=0.005)


def test_surface_length_of_a_square_converges_to_its_perimeter():
    """A unit square of particles: the contour lies dx/2 out, so the square it follows has side 1
    exactly; only its corners are rounded (by a radius of a few dx), which shortens it by a
    length proportional to dx: the deficit is positive, below 4 dx, and halves with dx."""
    deficit = {}
    for N in (20, 40):
        dx = 1.0 / N
        x, y = lattice(dx, lambda X, Y: (abs(X) < 0.5) & (abs(Y) < 0.5), 0.6)
        assert x.size == N * N
        deficit[N] = 4.0 - ls.surface_length(x, y, dx)
        assert 0.0 < deficit[N] < 4.0 * dx, (N, deficit[N])
    assert deficit[20] / deficit[40] == pytest.approx(2.0, rel=0.05)


def test_l_sph_is_the_perimeter_on_a_ring_disc():
    assert abs(rel(measured("ring", 40)["L_SPH"], 2 * math.pi)) < 0.02


def test_single_particle_is_spray_and_threads_do_not_change_results():
    m = ls.measure(np.array([0.3]), np.array([0.2]), None, 0.05)
    # a lone particle is a closed piece of fluid but not a resolved drop: counted as a fragment
    assert m["n_drops"] == 0 and m["n_fragments"] == 1 and m["n_surface"] == 1
    assert m["L_F_drops"] == 0.0 and m["L_F"] > 0
    assert m["L_F"] == pytest.approx(math.pi * 0.05, rel=0.15)   # a disc of radius dx/2
    numba = pytest.importorskip("numba")
    x, y, vol, dx = cartesian_disc(20)
    prev = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = ls.levelset(x, y, dx, vol)
        numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
        two = ls.levelset(x, y, dx, vol)
    finally:
        numba.set_num_threads(prev)
    assert np.array_equal(one["phi"], two["phi"]) and np.array_equal(one["c"], two["c"])
    assert np.array_equal(one["surface"], two["surface"])


def test_levelset_fields_are_signed_and_clipped():
    x, y, vol, dx = ring(20)
    d = ls.levelset(x, y, dx, vol)
    h = 2.0 * dx
    assert d["spacing"] == pytest.approx(0.5 * dx)
    assert d["phi"].max() == pytest.approx(2 * h) and d["phi"].min() == pytest.approx(-2 * h)
    # the mesh covers the bounding box plus at least 2h
    assert d["x0"] <= x.min() - 2 * h and d["y0"] <= y.min() - 2 * h
    assert d["x0"] + d["spacing"] * (d["phi"].shape[1] - 1) >= x.max() + 2 * h
    centre = (int(round(-d["y0"] / d["spacing"])), int(round(-d["x0"] / d["spacing"])))
    assert d["phi"][centre] > 0 and d["c"][centre] == pytest.approx(1.0, abs=0.02)


# ---------------------------------------------------------------------------------------------
# the surface dataset
# ---------------------------------------------------------------------------------------------
def synthetic_run(status="unstable", dE=2.0):
    """Two good snapshots (ring discs of radius 1 and 0.9 at dx = 0.05) and a NaN row."""
    x0, y0, dx = ring_disc(20)
    x1, y1, _ = ring_disc(20, R=0.9)
    nan = np.full(x0.size, np.nan)
    m = np.full(x0.size, math.pi / x0.size)
    rho = np.vstack([np.ones(x0.size), np.full(x0.size, 1 / 0.81), nan])
    t = np.linspace(0.0, 2.0, 21)
    attrs = {"dx": dx, "sigma": 0.5, "kernel_ratio": 4.0, "status": status,
             "status_reason": "test", "case": "synthetic"}
    if dE is not None:
        attrs["dE"] = dE
    return xr.Dataset(
        {
            "x": (("t_snap", "particle"), np.vstack([x0, x1, nan])),
            "y": (("t_snap", "particle"), np.vstack([y0, y1, nan])),
            "rho": (("t_snap", "particle"), rho),
            "m": ("particle", m),
            "W_sigma": ("t", 0.1 * t ** 2),
        },
        coords={"t": t, "t_snap": ("t_snap", [0.0, 0.95, 2.0])},
        attrs=attrs,
    )


def test_surface_dataset_of_a_run():
    run = synthetic_run()
    ds = ls.surface(run)
    assert ds.sizes["t_snap"] == 2 and ds.attrs["snapshots_skipped"] == 1
    assert ds.attrs["case"] == "synthetic" and "title" in ds.attrs
    # the perimeters of the two discs (analytic), E_sigma = sigma L_F with sigma = 0.5
    perimeter = 2 * math.pi * np.array([1.0, 0.9025])
    # the second disc has spacing 0.045 < dx: the dx/2 offset puts its contour 0.0025 out
    np.testing.assert_allclose(ds["L_F"], perimeter, rtol=1e-3)
    np.testing.assert_allclose(ds["E_sigma"], 0.5 * perimeter, rtol=1e-3)
    np.testing.assert_allclose(ds["L_SPH"], perimeter, rtol=0.02)
    # W_sigma = 0.1 t^2 sampled every 0.1: linear interpolation at 0.95 gives (0.081 + 0.1)/2
    np.testing.assert_allclose(ds["W_sigma"], [0.0, 0.0905], rtol=1e-9)
    # gap = ((E_sigma0 - E_sigma) - W_sigma)/dE from the analytic perimeters: 0.1079; the 1e-3 on
    # each perimeter allows 3e-3
    assert ds["gap"].values[0] == 0.0
    assert ds["gap"].values[1] == pytest.approx((0.5 * (perimeter[0] - perimeter[1]) - 0.0905) / 2.0, abs=3e-3)
    assert list(ds["n_drops"].values) == [1, 1]
    for name in ("L_F", "E_sigma", "L_SPH", "L_shepard", "n_drops", "W_sigma", "gap"):
        assert "units" in ds[name].attrs and "long_name" in ds[name].attrs
    assert ds["gap"].attrs["units"] == "1" and "scale" not in ds["gap"].attrs  # a pure number
    assert ds["L_F"].attrs["units"] == "1" and ds["L_F"].attrs["scale"] == "R"  # UDUNITS "1", scale R


def test_surface_without_dE_says_so_and_cli_writes_it(tmp_path):
    from rhodsph import io

    run = synthetic_run(status="unstable", dE=None)
    io.write(run, tmp_path / "run.nc")
    ls.main_levelset(tmp_path / "run.nc", tmp_path / "surface.nc")
    ds = io.read(tmp_path / "surface.nc")
    assert ds.attrs["dE_used"] == 1.0 and "absent" in ds.attrs["dE_note"]
    assert ds.sizes["t_snap"] == 2 and "Conventions" in ds.attrs
    assert ds["L_F"].values[0] == pytest.approx(2 * math.pi, rel=0.005)


def test_sigma_from_We_when_the_run_has_no_sigma():
    run = synthetic_run()
    del run.attrs["sigma"]
    run.attrs["We"] = 4.0
    ds = ls.surface(run)
    np.testing.assert_allclose(ds["E_sigma"], 0.25 * 2 * math.pi * np.array([1.0, 0.9025]), rtol=1e-3)
    run.attrs["We"] = math.inf
    assert np.all(ls.surface(run)["E_sigma"].values == 0.0)


def test_bad_input_is_an_input_error():
    from rhodsph.errors import InputError

    with pytest.raises(InputError, match="mesh_ratio"):
        ls.measure(*ring(10)[:3], 0.1, mesh_ratio=0.8)
    run = synthetic_run()
    del run.attrs["dx"]
    with pytest.raises(InputError, match="dx"):
        ls.surface(run)


def test_zero_dE_of_a_run_without_surface_tension_falls_back_to_one():
    ds = ls.surface(synthetic_run(dE=0.0))
    assert ds.attrs["dE_used"] == 1.0 and "not positive" in ds.attrs["dE_note"]


def test_complete_run_with_nan_snapshot_is_bad_input():
    with pytest.raises(ValueError, match="snapshot 2"):
        ls.surface(synthetic_run(status="complete"))


# ---------------------------------------------------------------------------------------------
# bad input
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("fn", [
    lambda x, y, dx: ls.free_surface(x, y, None, dx),
    lambda x, y, dx: ls.surface_length(x, y, dx),
    lambda x, y, dx: ls.measure(x, y, None, dx),
])
def test_bad_input_raises_value_error_naming_it(fn):
    x, y, _, dx = ring(10)
    with pytest.raises(ValueError, match="empty"):
        fn(np.array([]), np.array([]), dx)
    xb = x.copy()
    xb[3] = np.nan
    with pytest.raises(ValueError, match="x contains non-finite"):
        fn(xb, y, dx)
    yb = y.copy()
    yb[0] = np.inf
    with pytest.raises(ValueError, match="y contains non-finite"):
        fn(x, yb, dx)
    for bad in (0.0, -0.1, float("nan")):
        with pytest.raises(ValueError, match="dx"):
            fn(x, y, bad)


def test_bad_method_and_run_attributes():
    x, y, _, dx = ring(10)
    with pytest.raises(ValueError, match="method"):
        ls.surface_length(x, y, dx, method="spline")
    run = synthetic_run()
    del run.attrs["dx"]
    with pytest.raises(ValueError, match="dx"):
        ls.surface(run)


def test_spray_is_left_out_of_the_drops_length():
    x, y, vol, dx = ring(20)
    # a drop plus three lone particles of spray far from it
    xs = np.concatenate([x, [2.0, -2.5, 0.3]])
    ys = np.concatenate([y, [0.0, 1.0, 3.0]])
    m = ls.measure(xs, ys, vol, dx)
    assert m["n_drops"] == 1 and m["n_fragments"] == 3
    assert m["L_F_drops"] == pytest.approx(2 * math.pi, rel=5e-3)
    assert m["L_F"] > m["L_F_drops"] + 3 * 0.5 * math.pi * dx  # each lone particle adds ~ pi dx
