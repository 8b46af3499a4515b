"""rhodsph.datasets and rhodsph.figures: the energy and stability datasets and the five figures,
on small synthetic datasets with known answers (no solver run), plus the `rhodsph figure` command
and its exit statuses."""
from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

from rhodsph import analysis, datasets, figures, io

DE = 2 * math.pi


def _run(N, scheme="rhod", case="coalescence", t_end=2.0, status="complete", t_stop=None, n_rows=201,
         snapshots=10, wall=None, closure=1e-3, c0=20.0, cfl=1.0, particles=40):
    """A run dataset with the interface.md variables; W_sigma = t/2, E_tot drifting by `closure` dE."""
    t_last = t_end if t_stop is None else t_stop
    t = np.linspace(0.0, t_last, n_rows)
    ek = 0.5 * DE * np.exp(-t)
    w = 0.5 * t * DE
    q = 0.1 * t * DE
    etot = 0.5 * DE + closure * DE * t / t_end
    ts = np.linspace(0.0, t_end, snapshots + 1)
    ts = ts[ts <= t_last + 1e-12]
    rng = np.random.default_rng(N)
    ang = rng.uniform(0, 2 * np.pi, particles)
    x = np.stack([np.cos(ang) * (1 + 0.3 * k / len(ts)) for k in range(len(ts))])
    y = np.stack([np.sin(ang) for _ in ts])
    series = {n: ("t", v, {"units": "rho0 U_ref^2 R^2", "long_name": n}) for n, v in
              dict(E_K=ek, E_C=1e-4 * ek, Q_diss=q, W_sigma=w, E_tot=etot, P_sigma=np.full_like(t, 0.5 * DE),
                   P_v=-0.1 * DE + 0 * t, P_N=0 * t, P_diss=-0.1 * DE + 0 * t, dt=np.full_like(t, 1e-3)).items()}
    snap = {n: (("t_snap", "particle"), v, {"units": "1", "long_name": n}) for n, v in
            dict(x=x, y=y, u=0 * x, v=0 * x, rho=1 + 0 * x, p=x * y, free_surface=np.ones_like(x, dtype=np.int8)).items()}
    ds = xr.Dataset({**series, **snap, "m": ("particle", np.full(particles, 0.01), {"units": "rho0 R^2"})},
                    coords={"t": ("t", t, {"units": "R/U_ref"}), "t_snap": ("t_snap", ts, {"units": "R/U_ref"})})
    ds.attrs.update(case=case, N=N, dx=1.0 / N, Re=242.0, We=0.5857864376269049, sigma=1.7071, mu=1 / 242,
                    c0=c0, cfl=cfl, scheme=scheme, kernel_ratio=4.0, R_W=4.0 / N, t_end=t_end, status=status,
                    status_reason="" if status == "complete" else f"density left [0.5, 1.5] rho0 at t = {t_last:.6g}",
                    wall_time_s=wall if wall is not None else 1e-3 * N ** 3, n_steps=10 * N, n_particles=particles,
                    particle_steps_per_s=1e5, threads=1, rhodsph_version="test", config_json="{}",
                    dE=DE, t0=2.0 / N, U_ref=1.0, E_sigma0=4 * math.pi * 1.7071, omega2=0.8, period=2 * math.pi / 0.8)
    return ds


def _surface(run, gap_amp=1.0, drops=None):
    ts = run["t_snap"].values
    N = run.attrs["N"]
    gap = gap_amp * N ** -2.0 * np.ones_like(ts)
    w = np.interp(ts, run["t"].values, run["W_sigma"].values)
    es0 = 10.0
    es = es0 - w - gap * DE           # so that ((E_sigma[0] - E_sigma) - W_sigma)/dE = gap
    es[0] = es0
    gap[0] = 0.0
    n_drops = np.ones(ts.size, dtype=np.int32) if drops is None else np.asarray(drops[:ts.size], np.int32)
    v = lambda a: ("t_snap", a, {"units": "1", "long_name": "x"})  # noqa: E731
    ds = xr.Dataset({"L_F": v(es / 1.7071), "E_sigma": v(es), "L_SPH": v(es / 1.7071), "L_shepard": v(es / 1.7071),
                     "n_drops": v(n_drops), "W_sigma": v(w), "gap": v(gap)}, coords={"t_snap": ts})
    ds.attrs.update(run.attrs)
    return ds


def _write_pair(tmp_path, run, surf, tag):
    r, s = tmp_path / f"run_{tag}.nc", tmp_path / f"surface_{tag}.nc"
    io.write(run, r)
    io.write(surf, s)
    return r, s


def _pairs(case, scheme):
    """(runs, surfaces) of one case and scheme, N = 10, 20, 40; delta-plus N=40 unstable."""
    runs, surfs = [], []
    for N in (10, 20, 40):
        unstable = scheme == "delta-plus" and N == 40
        run = _run(N, scheme, case, status="unstable" if unstable else "complete", t_stop=1.05 if unstable else None)
        runs.append(run)
        surfs.append(_surface(run, drops=[1, 1, 1, 2, 2, 2, 1, 1, 1, 1, 1]))
    return runs, surfs


@pytest.fixture
def energy_files(tmp_path):
    """Energy datasets of two cases x two schemes, N = 10, 20, 40; delta-plus N=40 unstable."""
    out = []
    for case in ("coalescence", "oscillating-drop"):
        for scheme in ("rhod", "delta-plus"):
            ds = datasets.energy_dataset(*_pairs(case, scheme), n_t=101, label=case, variant=scheme)
            path = tmp_path / f"energy_{case}_{scheme}.nc"
            io.write(ds, path)
            out.append(path)
    return out


def test_energy_dataset_from_files_is_the_one_from_datasets(tmp_path):
    """figures.energy_dataset (paths, the documented interface) equals datasets.energy_dataset of
    the same datasets in memory, variable for variable, bit for bit."""
    runs, surfs = _pairs("coalescence", "delta-plus")
    paths = [_write_pair(tmp_path, r, s, k) for k, (r, s) in enumerate(zip(runs, surfs))]
    from_files = figures.energy_dataset([r for r, _ in paths], [s for _, s in paths], n_t=101)
    in_memory = datasets.energy_dataset(runs[::-1], surfs[::-1], n_t=101)  # any order of N
    assert set(from_files.variables) == set(in_memory.variables)
    for name in in_memory.variables:
        np.testing.assert_array_equal(from_files[name].values, in_memory[name].values, err_msg=name)
    assert {k: v for k, v in from_files.attrs.items() if k != "history"} == \
        {k: v for k, v in in_memory.attrs.items() if k != "history"}


def test_energy_dataset_merges_along_N(energy_files):
    e = io.read(energy_files[1])  # coalescence, delta-plus
    assert list(e["N"].values) == [10, 20, 40]
    assert e["E_K"].dims == ("N", "t") and e["t"].size == 101
    assert e["gap"].dims == ("N", "t_snap")
    assert list(e["status"].values) == ["complete", "complete", "unstable"]
    # the unstable run stops at t = 1.05: NaN after, finite before
    t = e["t"].values
    ek = e["E_K"].sel(N=40).values
    assert np.all(np.isfinite(ek[t <= 1.05])) and np.all(np.isnan(ek[t > 1.06]))
    assert float(e["t_reached"].sel(N=40)) == pytest.approx(1.05)
    assert np.allclose(e["closure_error"].sel(N=10), 1e-3, rtol=1e-6)
    assert np.allclose(e["gap_end"].values, [10 ** -2, 20 ** -2, 40 ** -2])
    assert np.allclose(e["t0_N"].values, [0.2, 0.1, 0.05])
    assert e.attrs["label"] == "coalescence" and e.attrs["variant"] == "delta-plus"
    assert e.attrs["dE"] == pytest.approx(DE)
    for v in ("E_K", "gap", "wall_time_s", "closure_error"):
        assert "units" in e[v].attrs and "long_name" in e[v].attrs


def test_energy_dataset_rejects_mixed_schemes():
    from rhodsph.errors import InputError

    runs = [_run(10, "rhod"), _run(20, "plain")]
    with pytest.raises(InputError, match="scheme"):
        datasets.energy_dataset(runs, [_surface(r) for r in runs])
    with pytest.raises(InputError, match="one surface per run"):
        datasets.energy_dataset(runs, [_surface(runs[0])])


def _check_outputs(paths):
    for p in paths:
        assert p.exists() and p.stat().st_size > 5000, p
    assert paths[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert paths[1].read_bytes()[:5] == b"%PDF-"


def test_fig2_shift_meets_minus_w_sigma(energy_files, tmp_path):
    outs = [tmp_path / "fig2.png", tmp_path / "fig2.pdf"]
    info = figures.draw("fig2", [energy_files[0]], outs, N=20)
    _check_outputs(outs)
    # the first snapshot after contact (t0 = 0.1) is t = 0.2: the shift is the gap there
    assert info["N"] == 20 and info["gap"] == pytest.approx(20 ** -2.0, rel=1e-6)


def test_fig2_default_N_is_the_finest_complete_and_unstable_is_drawn(energy_files, tmp_path):
    assert figures.draw("fig2", [energy_files[0]], tmp_path / "a.png")["N"] == 40
    assert figures.draw("fig2", [energy_files[1]], tmp_path / "b.png")["N"] == 20
    info = figures.draw("fig2", [energy_files[1]], tmp_path / "c.png", N=40)  # the unstable one
    assert np.isfinite(info["gap"])


def test_fig2_from_a_run_and_its_surface(tmp_path):
    run = _run(20)
    r, s = _write_pair(tmp_path, run, _surface(run), "x")
    info = figures.draw("fig2", [r, s], tmp_path / "f.png")
    assert info["N"] == 20 and info["gap"] == pytest.approx(20 ** -2.0, rel=1e-6)


def test_fig4_marks_break_up_and_reconnection(tmp_path):
    run = _run(20, case="oscillating-drop")
    drops = [1, 1, 1, 2, 2, 3, 2, 1, 1, 1, 1]
    r, s = _write_pair(tmp_path, run, _surface(run, drops=drops), "o")
    energy = tmp_path / "energy.nc"
    io.write(datasets.energy_dataset([run], [io.read(s)], n_t=51), energy)
    outs = [tmp_path / "fig4.png", tmp_path / "fig4.pdf"]
    info = figures.draw("fig4", [energy, r], outs)
    _check_outputs(outs)
    ts = run["t_snap"].values
    # the one-snapshot 3 at index 5 is a flicker: one break-up (index 3), one reconnection (7)
    assert info["break_up"] == pytest.approx([ts[3]])
    assert info["reconnection"] == pytest.approx([ts[7]])
    letters = [p for p, _ in info["panels"]]
    assert letters == ["a", "b", "c", "d"]
    assert dict(info["panels"])["c"] == pytest.approx(ts[3]) and dict(info["panels"])["d"] == pytest.approx(ts[7])
    raw = figures.draw("fig4", [energy, r], tmp_path / "raw.png", persist=1)
    assert raw["break_up"] == pytest.approx([ts[3], ts[5]]) and raw["reconnection"] == pytest.approx([ts[6], ts[7]])


def test_topology_events_ignore_nan_and_flickers():
    b, j = figures.topology_events([0, 1, 2, 3, 4], [1, np.nan, 2, 1, np.nan])
    assert b == [2.0] and j == [3.0]
    t = np.arange(8.0)
    assert figures.topology_events(t, [1, 1, 2, 1, 1, 3, 3, 3], persist=2) == ([5.0], [])
    assert figures.topology_events(t, [1, 1, 1, 1, 1, 1, 1, 2], persist=2) == ([7.0], [])  # at the end


def test_observed_order():
    N = np.array([10, 20, 40, 80])
    assert figures.observed_order(N, 3.0 * N ** -1.5) == pytest.approx(1.5)
    assert figures.observed_order(N, -3.0 * N ** -2.0) == pytest.approx(2.0)  # sign does not matter
    assert math.isnan(figures.observed_order([10, 20], [np.nan, 1.0]))


def test_observed_order_only_where_the_error_falls():
    """A rise at coarse N is left out of the fit; a rise at the finest N leaves no order."""
    N = np.array([10, 20, 40, 80])
    err = 3.0 * N ** -1.0
    err[0] = 0.5 * err[1]  # N = 10 below N = 20: not part of a falling sequence
    assert analysis.monotone_tail(N, err) == [1, 2, 3]
    assert figures.observed_order(N, err) == pytest.approx(1.0)
    rising = 3.0 * N ** -1.0
    rising[-1] = 2.0 * rising[-2]
    assert analysis.monotone_tail(N, rising) == [3]
    assert math.isnan(figures.observed_order(N, rising))
    assert analysis.monotone_tail(N[::-1], err[::-1]) == [2, 1, 0]  # indices into the order given


def test_gap_window_and_its_statistics():
    ts = np.linspace(0.0, 3.0, 7)  # 0, 0.5, ..., 3
    gap = np.array([0.0, 0.1, 0.4, 0.5, 0.3, 0.6, np.nan])
    # coalescence: from contact + 0.5 on, finite gaps only
    w = analysis.gap_window(ts, gap, np.ones(7), "coalescence", t0=1.0)
    assert list(np.flatnonzero(w)) == [3, 4, 5]
    assert analysis.window_stats(ts, gap, w) == pytest.approx((1.4 / 3, 0.3, 0.6))
    # break-up: the snapshots before the first one with two drops
    w = analysis.gap_window(ts, gap, [1, 1, 1, 2, 2, 1, 1], "oscillating-drop")
    assert list(np.flatnonzero(w)) == [0, 1, 2]
    assert all(math.isnan(v) for v in analysis.window_stats(ts, gap, np.zeros(7, bool)))


def test_convergence_orders(energy_files, tmp_path):
    outs = [tmp_path / "conv.png", tmp_path / "conv.pdf"]
    info = figures.draw("convergence", energy_files, outs, instants={"coalescence": [0.6]})
    _check_outputs(outs)
    assert info["orders"][("coalescence", "rhod", "end")] == pytest.approx(2.0)
    assert info["orders"][("coalescence", "rhod", "t = 0.6")] == pytest.approx(2.0)
    assert info["orders"][("oscillating-drop", "delta-plus", "end")] == pytest.approx(2.0)


def test_speed_accuracy_picks_the_cheapest_setting_within_tolerance(energy_files, tmp_path):
    """The energy panels alone (the validation panels: tests/test_figures_validation.py)."""
    outs = [tmp_path / "sa.png", tmp_path / "sa.pdf"]
    info = figures.draw("speed-accuracy", energy_files, outs, tolerance=0.005)
    _check_outputs(outs)
    # closure 1e-3 everywhere: the cheapest run, N = 10 (10 N steps x 40 particles = 4000)
    cost, label, N = info["choices"]["closure"][:3]
    assert N == 10 and cost == pytest.approx(4000)
    # |gap_end| = N^-2, zero in theory for the oscillating drop only: within 0.005 first at N = 20
    cost, label, N = info["choices"]["gap"][:3]
    assert label.startswith("oscillating-drop") and N == 20 and cost == pytest.approx(8000)
    info = figures.draw("speed-accuracy", energy_files, tmp_path / "sb.png", tolerance=0.005, cost="wall_time_s")
    assert info["choices"]["gap"][0] == pytest.approx(8.0)  # wall 1e-3 N^3
    info = figures.draw("speed-accuracy", energy_files, tmp_path / "sc.png", tolerance=1e-9)
    assert info["choices"]["closure"] is None and info["choices"]["gap"] is None


def test_stability_dataset_and_map(tmp_path):
    runs = []
    grid = dict(schemes=["rhod", "plain"], N=[10], c0=[10.0, 20.0], cfl=[1.0, 2.0])
    for sch in grid["schemes"]:
        for c0 in grid["c0"]:
            for cfl in grid["cfl"]:
                bad = sch == "plain" and cfl == 2.0
                r = _run(10, sch, "oscillating-drop", status="unstable" if bad else "complete",
                         t_stop=0.3 if bad else None, c0=c0, cfl=cfl, snapshots=1)
                # the last state: 40 particles evenly round a circle, 1.6 dx apart (no clump)
                ang = np.linspace(0.0, 2 * np.pi, r.sizes["particle"], endpoint=False)
                r["x"].values[-1], r["y"].values[-1] = np.cos(ang), np.sin(ang)
                runs.append(r)
    # rhod at c0 = 20, CFL = 2 completed but clumped: half its particles paired 0.1 dx apart
    clumped = runs[3]
    clumped["x"].values[-1, 1::2] = clumped["x"].values[-1, 0::2] + 0.01
    clumped["y"].values[-1, 1::2] = clumped["y"].values[-1, 0::2]
    ds = datasets.stability_dataset(runs[:-1], t_end=2.0, **grid)  # one point left out
    assert ds["stable"].dims == ("scheme", "N", "c0", "cfl")
    assert int((ds["stable"] == 1).sum()) == 5 and int((ds["stable"] == 0).sum()) == 2
    assert "tensile clumping: 100 %" in str(ds["status_reason"].sel(scheme="rhod", N=10, c0=20.0, cfl=2.0).values)
    assert float(ds["clumped_fraction"].sel(scheme="rhod", N=10, c0=10.0, cfl=1.0)) == 0.0
    assert int(ds["stable"].sel(scheme="plain", N=10, c0=20.0, cfl=2.0)) == -1
    assert "density" in str(ds["status_reason"].sel(scheme="plain", N=10, c0=10.0, cfl=2.0).values)
    assert float(ds["t_reached"].sel(scheme="plain", N=10, c0=10.0, cfl=2.0)) == pytest.approx(0.3)
    f = tmp_path / "stability.nc"
    io.write(ds, f)
    outs = [tmp_path / "st.png", tmp_path / "st.pdf"]
    info = figures.draw("stability", [f], outs)
    _check_outputs(outs)
    assert info["stable"] == 5 and info["unstable"] == 2
    with pytest.raises(ValueError, match="grid"):
        datasets.stability_dataset(runs, schemes=["rhod"], N=[10], c0=[10.0], cfl=[1.0])
    # the documented path-taking builder gives the same map
    paths = []
    for k, run in enumerate(runs[:-1]):
        paths.append(tmp_path / f"s{k}.nc")
        io.write(run, paths[-1])
    again = figures.stability_dataset(paths, t_end=2.0, **grid)
    np.testing.assert_array_equal(again["stable"].values, ds["stable"].values)
    np.testing.assert_array_equal(again["closure_error"].values, ds["closure_error"].values)
    # a second scene's map (its own grid and t_end) adds a row of panels per N; the counts add up
    coal = [_run(10, sch, "coalescence", c0=20.0, cfl=1.0, snapshots=1) for sch in ("rhod", "plain")]
    for r in coal:
        ang = np.linspace(0.0, 2 * np.pi, r.sizes["particle"], endpoint=False)
        r["x"].values[-1], r["y"].values[-1] = np.cos(ang), np.sin(ang)
    ds2 = datasets.stability_dataset(coal, t_end=0.6, schemes=["rhod", "plain"], N=[10], c0=[20.0], cfl=[1.0])
    f2 = tmp_path / "stability2.nc"
    io.write(ds2, f2)
    info = figures.draw("stability", [f, f2], outs)
    assert info["stable"] == 7 and info["unstable"] == 2 and info["label_overlaps"] == 0


def test_stability_map_labels_do_not_overlap_on_a_full_grid_of_failures(tmp_path):
    """config/stability.yaml's grid (4 c0 x 6 CFL, two schemes) with every run failed and the
    longest labels the map writes: no failure label overlaps another or leaves its panel, the
    limit line's row included (the legend names the line)."""
    grid = dict(schemes=["delta-plus", "plain"], N=[40], c0=[5.0, 10.0, 20.0, 40.0], cfl=[0.5, 1.0, 1.5, 2.0, 2.5, 3.0])
    ds = datasets.stability_dataset([], t_end=14.0, **grid)
    ds["stable"][:] = 0
    ds["t_reached"][:] = 0.0188074
    ds["status_reason"].values[:] = "tensile clumping: 29 % of the particles within 0.5 dx of another"
    ds.attrs.update(case="oscillating-drop", Re=194.0, We=9.375)
    f = tmp_path / "stability.nc"
    io.write(ds, f)
    info = figures.draw("stability", [f], tmp_path / "st.png")
    assert info["unstable"] == 48 and info["label_overlaps"] == 0


def test_stability_merge_builds_one_map_from_pieces_run_in_several_results_trees(tmp_path, capsys):
    """benchmarks/stability_merge.py: the map's runs from two results trees land on the config's
    grid; a run found in both comes from the first root named, a run off the grid is left out,
    a point found nowhere is "not run"; the figure draws the merged map."""
    import yaml
    from conftest import benchmark

    merge = benchmark("stability_merge")
    grid = dict(case=["oscillating-drop"], t_end={"oscillating-drop": 2.0}, N=[10], schemes=["rhod", "plain"],
                c0=[10.0, 20.0], cfl=[1.0, 2.0])
    cfg = tmp_path / "grid.yaml"
    cfg.write_text(yaml.safe_dump({"stability": grid}))

    def put(root, scheme, c0, cfl, status):
        r = _run(10, scheme, "oscillating-drop", status=status, t_stop=0.3 if status != "complete" else None,
                 c0=c0, cfl=cfl, snapshots=1)
        ang = np.linspace(0.0, 2 * np.pi, r.sizes["particle"], endpoint=False)  # no clump
        r["x"].values[-1], r["y"].values[-1] = np.cos(ang), np.sin(ang)
        path = tmp_path / root / "stability" / "oscillating-drop" / scheme / "N10" / f"c0_{c0:g}-cfl_{cfl:g}" / "run.nc"
        path.parent.mkdir(parents=True)
        io.write(r, path)

    put("a", "rhod", 10.0, 1.0, "unstable")
    put("a", "rhod", 20.0, 2.0, "complete")
    put("b", "rhod", 10.0, 1.0, "complete")  # the same run in the second root: the first wins
    put("b", "plain", 20.0, 1.0, "unstable")
    put("b", "plain", 40.0, 1.0, "complete")  # c0 = 40 is off the grid
    merge.main([str(tmp_path / "a"), str(tmp_path / "b"), "-o", str(tmp_path / "m"), "--config", str(cfg)])
    f = tmp_path / "m" / "stability" / "oscillating-drop" / "stability.nc"
    ds = io.read(f)
    st = ds["stable"].sel(N=10)
    assert int(st.sel(scheme="rhod", c0=10.0, cfl=1.0)) == 0
    assert int(st.sel(scheme="rhod", c0=20.0, cfl=2.0)) == 1
    assert int(st.sel(scheme="plain", c0=20.0, cfl=1.0)) == 0
    assert int((st == -1).sum()) == 5 and ds.attrs["t_end"] == 2.0
    assert "3 of 8 runs found" in capsys.readouterr().out
    info = figures.draw("stability", [f], tmp_path / "m.png")
    assert info["stable"] == 1 and info["unstable"] == 2

    # completing the map later from its merged file: the map fills what no root holds, a run wins
    put("c", "plain", 10.0, 2.0, "complete")  # a new point
    put("c", "rhod", 20.0, 2.0, "unstable")  # the map says stable: the run wins
    merge.main([str(tmp_path / "c"), "--maps", str(f), "-o", str(tmp_path / "m2"), "--config", str(cfg)])
    ds2 = io.read(tmp_path / "m2" / "stability" / "oscillating-drop" / "stability.nc")
    st2 = ds2["stable"].sel(N=10)
    assert int(st2.sel(scheme="plain", c0=10.0, cfl=2.0)) == 1
    assert int(st2.sel(scheme="rhod", c0=20.0, cfl=2.0)) == 0
    assert int(st2.sel(scheme="rhod", c0=10.0, cfl=1.0)) == 0  # from the map
    assert int(st2.sel(scheme="plain", c0=20.0, cfl=1.0)) == 0  # from the map
    assert int((st2 == -1).sum()) == 4
    assert "2 of 8 runs found, 2 points from earlier maps" in capsys.readouterr().out
    other = dict(grid, t_end={"oscillating-drop": 3.0})  # a map of another experiment is refused
    cfg.write_text(yaml.safe_dump({"stability": other}))
    with pytest.raises(SystemExit, match="t_end"):
        merge.main([str(tmp_path / "c"), "--maps", str(f), "-o", str(tmp_path / "m3"), "--config", str(cfg)])


def test_draw_rejects_bad_names_and_inputs(energy_files, tmp_path):
    with pytest.raises(ValueError, match="unknown figure"):
        figures.draw("fig3", energy_files, tmp_path / "x.png")
    with pytest.raises(FileNotFoundError):
        figures.draw("fig2", [tmp_path / "missing.nc"], tmp_path / "x.png")
    with pytest.raises(ValueError, match="stability dataset"):
        figures.draw("stability", energy_files, tmp_path / "x.png")
    with pytest.raises(ValueError, match="N = 30"):
        figures.draw("fig2", [energy_files[0]], tmp_path / "x.png", N=30)


def test_cli_figure(energy_files, tmp_path):
    from rhodsph.cli import main

    out = tmp_path / "cli.png"
    assert main(["figure", "convergence", *map(str, energy_files), "-o", str(out)]) == 0
    assert out.exists() and out.stat().st_size > 5000
    assert main(["figure", "fig2", str(tmp_path / "nope.nc"), "-o", str(out)]) == 2


def test_cli_exits_2_with_one_sentence_for_bad_input(energy_files, tmp_path, capsys):
    from rhodsph.cli import main

    out = str(tmp_path / "x.png")
    for argv, word in [(["figure", "fig3", str(energy_files[0]), "-o", out], "unknown figure"),
                       (["figure", "fig2", str(energy_files[0]), "--set", "N=30", "-o", out], "N = 30"),
                       (["figure", "fig2", str(energy_files[0]), "--set", "colour=red", "-o", out], "colour"),
                       (["case", "static-drop", "--N", "10", "--set", "c0=-1", "-o", out], "c0"),
                       (["case", "static-drop", "--N", "3", "-o", out], "N (= R/dx)"),
                       (["run", str(energy_files[0]), "--t-end", "1", "-o", out], "cannot read case file")]:
        capsys.readouterr()
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert word in err and "Traceback" not in err and len(err.strip().splitlines()) == 1, (argv, err)


def test_cli_exits_1_with_the_traceback_for_an_internal_error(energy_files, tmp_path, monkeypatch, capsys):
    """A ValueError from inside the code is a bug, not a user mistake."""
    from rhodsph.cli import main

    def broken(inputs, output):
        raise ValueError("an internal inconsistency")

    monkeypatch.setitem(figures.DRAW, "convergence", broken)
    assert main(["figure", "convergence", str(energy_files[0]), "-o", str(tmp_path / "x.png")]) == 1
    err = capsys.readouterr().err
    assert "Traceback (most recent call last)" in err and "ValueError: an internal inconsistency" in err


def test_figures_are_byte_reproducible_from_the_same_datasets(energy_files, tmp_path):
    """Drawing a figure twice from the same files gives the same bytes, PNG and PDF."""
    run = _run(20, case="oscillating-drop")
    r = tmp_path / "run.nc"
    io.write(run, r)
    for name, inputs in (("fig2", energy_files[:1]), ("fig4", [energy_files[2], r]), ("convergence", energy_files)):
        first = [tmp_path / f"{name}_1.png", tmp_path / f"{name}_1.pdf"]
        second = [tmp_path / f"{name}_2.png", tmp_path / f"{name}_2.pdf"]
        figures.draw(name, inputs, first)
        figures.draw(name, inputs, second)
        for a, b in zip(first, second):
            assert a.read_bytes() == b.read_bytes(), (name, a.suffix)


def test_fig2_gap_is_the_contact_gap_of_the_analysis(energy_files, tmp_path):
    from rhodsph import analysis

    info = figures.draw("fig2", energy_files[:1], tmp_path / "f.png")
    e = io.read(energy_files[0]).sel(N=info["N"])
    t0 = float(e["t0_N"])
    assert (info["gap"], info["t_gap"]) == analysis.contact_gap(e["t_snap"].values, e["gap"].values, t0)
    assert info["t_gap"] >= t0 + analysis.CONTACT_GAP_DELAY - 1e-9
    assert info["gap"] == pytest.approx(info["N"] ** -2.0)  # the synthetic surface's gap


def test_contact_gap_reads_the_jump_after_contact():
    from rhodsph import analysis

    ts = np.array([0.0, 0.1, 0.3, 0.7, 1.0])
    gap = np.array([0.0, 0.01, 0.3, 0.5, 0.4])
    assert analysis.contact_gap(ts, gap, t0=0.2) == (pytest.approx(0.49), 0.7)  # 0.5 - 0.01, at t0 + 0.5
    assert all(math.isnan(v) for v in analysis.contact_gap(ts, gap, t0=0.8))
    # a snapshot one ulp before t0 is at contact, not before it: the answer must not flip
    t0 = 6.1 / 61  # 0.1, and t_snap = 6.1 * 1 / 61 computed either way
    ts2 = np.array([0.0, np.nextafter(t0, 0.0), 0.7])
    g2 = np.array([0.0, 0.3, 0.5])
    assert analysis.contact_gap(ts2, g2, t0) == analysis.contact_gap(np.array([0.0, t0, 0.7]), g2, t0)
    assert analysis.contact_gap(ts2, g2, t0)[0] == pytest.approx(0.5)


def test_convergence_keeps_an_unstable_runs_last_value_off_the_end_curve(energy_files, tmp_path):
    e = io.read(energy_files[1])  # coalescence, delta-plus: N = 40 unstable
    assert list(e["status"].values) == ["complete", "complete", "unstable"]
    e["gap_end"].values[-1] = 0.9  # its last good snapshot: not an end value like the others'
    path = tmp_path / "e.nc"
    io.write(e, path)
    info = figures.draw("convergence", [path], tmp_path / "c.png")
    assert info["orders"][("coalescence", "delta-plus", "end")] == pytest.approx(2.0)  # N = 10, 20 only


def test_w_corr_is_drawn_only_where_it_is_not_negligible():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import xarray as xr

    t = np.linspace(0.0, 1.0, 11)
    for amp, drawn in ((0.2, True), (0.001, False)):
        fig, ax = plt.subplots()
        e = xr.Dataset({"W_corr": ("t", amp * DE * t)})
        assert figures._draw_w_corr(ax, t, e, DE) == pytest.approx(amp)
        assert (len(ax.lines) == 1) == drawn
        plt.close(fig)


def test_every_cli_option_has_help_and_figure_help_lists_the_inputs(capsys):
    import argparse

    from rhodsph import cli

    parser = cli._parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, p in sub.choices.items():
        for action in p._actions:
            if isinstance(action, argparse._HelpAction):
                continue
            assert action.help and action.help != argparse.SUPPRESS, (name, action.dest)
    with pytest.raises(SystemExit):
        cli.main(["figure", "--help"])
    text = capsys.readouterr().out
    for fig in figures.NAMES:
        line = next((x for x in text.splitlines() if x.strip().startswith(fig + " ")), None)
        assert line is not None and ".nc" in line, fig  # each figure with the datasets it needs
