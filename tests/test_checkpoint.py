"""Checkpoints and resume: a run killed at any instant and resumed gives the dataset of the run
that was never stopped, bit for bit; a checkpoint of another run is refused with its reason."""
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr

import rhodsph
from rhodsph import cases, checkpoint
from rhodsph.errors import InputError

# attributes that say how and when a run was made, not what it computed
WALL_ATTRS = {"wall_time_s", "particle_steps_per_s", "threads", "history"}
T_END, SNAPS = 0.6, 4


def assert_same_run(a_path, b_path):
    a = xr.open_dataset(a_path, engine="netcdf4")
    b = xr.open_dataset(b_path, engine="netcdf4")
    with a, b:
        assert set(a.variables) == set(b.variables)
        for v in a.variables:
            assert a[v].dtype == b[v].dtype and np.array_equal(a[v].values, b[v].values), v
            assert a[v].attrs == b[v].attrs, v
        assert set(a.attrs) == set(b.attrs)
        for k in set(a.attrs) - WALL_ATTRS:
            assert a.attrs[k] == b.attrs[k], k


@pytest.fixture(scope="module")
def case_file(tmp_path_factory):
    d = tmp_path_factory.mktemp("ckpt")
    path = d / "case.nc"
    cases.coalescence(N=10).to_dataset().to_netcdf(path)
    return path


@pytest.fixture(scope="module")
def reference(case_file):
    """The run that was never stopped (one thread)."""
    out = case_file.parent / "reference.nc"
    assert cli(case_file, out, "--threads", "1").returncode == 0
    return out


def cli(case_file, out, *extra, fault=None, check_nothing_left=False):
    env = dict(os.environ)
    env.pop("RHODSPH_FAULT", None)
    if fault:
        env["RHODSPH_FAULT"] = fault
    cmd = [sys.executable, "-m", "rhodsph.cli", "run", str(case_file), "--t-end", str(T_END),
           "--snapshots", str(SNAPS), "--no-progress", "-o", str(out), *extra]
    return subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)


@pytest.mark.parametrize("fault", ["kill-after-checkpoint:3", "kill-in-checkpoint:4"])
def test_sigkill_mid_run_then_resume_is_bitwise_the_uninterrupted_run(case_file, reference, tmp_path, fault):
    out = tmp_path / "run.nc"
    r = cli(case_file, out, "--checkpoint-every", "10", "--threads", "2", fault=fault)
    assert r.returncode == -signal.SIGKILL
    assert not out.exists()  # nothing that looks finished
    left = sorted(checkpoint.folder(out).glob("step-*.npz"))
    assert 1 <= len(left) <= checkpoint.KEEP
    if fault.startswith("kill-in"):  # the half-written one never got its final name
        assert [p.name for p in left][-1] == "step-0000000030.npz"
        assert list(checkpoint.folder(out).glob(".step-*.part"))
    r = cli(case_file, out, "--checkpoint-every", "10", "--threads", "2", "--resume")
    assert r.returncode == 0, r.stderr
    assert_same_run(reference, out)
    assert not checkpoint.folder(out).exists()  # removed once the run is complete


def test_sigkill_at_a_random_instant_then_resume(tmp_path):
    # a real asynchronous kill: wait for a checkpoint, then SIGKILL whatever the run is doing
    case_file = tmp_path / "case.nc"
    cases.oscillating_drop(N=16).to_dataset().to_netcdf(case_file)
    ref, out = tmp_path / "ref.nc", tmp_path / "run.nc"
    args = ["run", str(case_file), "--t-end", "1.5", "--snapshots", "3", "--no-progress", "--threads", "1"]
    env = {k: v for k, v in os.environ.items() if k != "RHODSPH_FAULT"}
    p = subprocess.Popen([sys.executable, "-m", "rhodsph.cli", *args, "--checkpoint-every", "7", "-o", str(out)], env=env)
    deadline = time.time() + 300
    while not list(checkpoint.folder(out).glob("step-*.npz")) and p.poll() is None and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(0.3)
    p.send_signal(signal.SIGKILL)
    p.wait()
    if out.exists():
        pytest.skip("the run finished before it could be killed (machine too fast)")
    r = subprocess.run([sys.executable, "-m", "rhodsph.cli", *args, "--checkpoint-every", "7", "--resume", "-o", str(out)],
                       env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([sys.executable, "-m", "rhodsph.cli", *args, "-o", str(ref)], env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert_same_run(ref, out)


def test_sigkill_during_the_final_write_leaves_no_finished_file(case_file, reference, tmp_path):
    out = tmp_path / "run.nc"
    r = cli(case_file, out, "--checkpoint-every", "10", fault="kill-in-final-write")
    assert r.returncode == -signal.SIGKILL
    assert not out.exists()
    assert list(tmp_path.glob(".run.nc.*.part"))  # the complete but unrenamed temporary file
    r = cli(case_file, out, "--checkpoint-every", "10", "--resume")
    assert r.returncode == 0, r.stderr
    assert_same_run(reference, out)
    assert not list(tmp_path.glob(".run.nc.*.part"))


def suspended(case, path, **kw):
    with pytest.raises(checkpoint.Suspended) as exc:
        rhodsph.simulate(case, t_end=T_END, snapshots=SNAPS, path=path, progress=False, checkpoint_every=5,
                         max_wall_s=1e-9, **kw)
    return exc.value


def test_checkpoint_of_another_run_is_refused_with_the_reason(tmp_path):
    case = cases.coalescence(N=10)
    path = tmp_path / "run.nc"
    s = suspended(case, path)
    assert s.t > 0 and s.checkpoint.exists()
    with pytest.raises(InputError, match=r"t_end: checkpoint 0.6, this run 0.7"):
        rhodsph.simulate(case, t_end=0.7, snapshots=SNAPS, path=path, progress=False, resume=True)
    other = cases.coalescence(N=10, c0=25.0)
    with pytest.raises(InputError, match=r"options: checkpoint .*\"c0\": 20.0.*this run .*\"c0\": 25.0"):
        rhodsph.simulate(other, t_end=T_END, snapshots=SNAPS, path=path, progress=False, resume=True)
    with pytest.raises(InputError, match="N: checkpoint 10, this run 11"):
        rhodsph.simulate(cases.coalescence(N=11), t_end=T_END, snapshots=SNAPS, path=path, progress=False, resume=True)
    # without resume, existing checkpoints are not silently thrown away
    with pytest.raises(InputError, match="resume"):
        rhodsph.simulate(case, t_end=T_END, snapshots=SNAPS, path=path, progress=False)


def test_damaged_checkpoint_is_skipped_for_the_older_one_or_refused(tmp_path, caplog):
    case = cases.coalescence(N=10)
    path = tmp_path / "run.nc"
    suspended(case, path)
    rhodsph.simulate(case, t_end=T_END, snapshots=SNAPS, path=tmp_path / "ref.nc", progress=False)
    for _ in range(2):  # two more segments: two checkpoints kept
        suspended(case, path, resume=True)
    files = sorted(checkpoint.folder(path).glob("step-*.npz"))
    assert len(files) == 2
    data = files[-1].read_bytes()
    files[-1].write_bytes(data[: len(data) // 3])  # truncated
    ok = rhodsph.simulate(case, t_end=T_END, snapshots=SNAPS, path=path, progress=False, resume=True)
    assert "fails its checksum" in caplog.text or "cannot be read" in caplog.text
    assert ok.attrs["status"] == "complete"
    assert_same_run(tmp_path / "ref.nc", path)
    # every checkpoint damaged: refused, named
    path2 = tmp_path / "run2.nc"
    suspended(case, path2)
    (f,) = checkpoint.folder(path2).glob("step-*.npz")
    raw = bytearray(f.read_bytes())
    raw[len(raw) // 2] ^= 0xFF  # one flipped byte
    f.write_bytes(bytes(raw))
    with pytest.raises(InputError, match="no valid checkpoint"):
        rhodsph.simulate(case, t_end=T_END, snapshots=SNAPS, path=path2, progress=False, resume=True)


def test_two_runs_of_one_case_file_give_equal_datasets(case_file, reference, tmp_path):
    out = tmp_path / "again.nc"
    assert cli(case_file, out, "--threads", "2").returncode == 0
    assert_same_run(reference, out)
    a = xr.open_dataset(out, engine="netcdf4")
    with a:
        assert a.attrs["code_version"].startswith(rhodsph.__version__ + "+src.")
        assert a.attrs["model_surface_tension_BAND_LAMBDA"] == 0.95
        assert '"scheme": "rhod"' in a.attrs["config_json"]
    info = subprocess.run([sys.executable, "-m", "rhodsph.cli", "info", str(out)], capture_output=True, text=True)
    assert info.returncode == 0
    assert a.attrs["code_version"] in info.stdout and "BAND_LAMBDA=0.95" in info.stdout


def test_resume_needs_a_path():
    with pytest.raises(InputError, match="path"):
        rhodsph.simulate(cases.coalescence(N=10), t_end=0.1, resume=True, progress=False)
    with pytest.raises(InputError, match="checkpoint_every"):
        rhodsph.simulate(cases.coalescence(N=10), t_end=0.1, path="x.nc", checkpoint_every=0, progress=False)


def test_files_are_readable_as_the_umask_says(case_file, reference):
    mask = os.umask(0)
    os.umask(mask)
    assert os.stat(reference).st_mode & 0o777 == 0o666 & ~mask
