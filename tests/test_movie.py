"""rhodsph.movie and `rhodsph movie`: a tiny real run animated to a GIF with one frame per
snapshot (PillowWriter; MP4 only where ffmpeg is on PATH), and bad input refused before drawing."""
from __future__ import annotations

import shutil

import pytest

from rhodsph import io


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    import rhodsph
    from rhodsph import cases

    path = tmp_path_factory.mktemp("movie") / "run.nc"
    rhodsph.simulate(cases.static_drop(N=8), t_end=0.05, snapshots=5, path=path, progress=False)
    return path


def _gif_frames(path):
    from PIL import Image

    with Image.open(path) as im:
        assert im.format == "GIF"
        return im.n_frames


def test_movie_is_a_gif_with_one_frame_per_snapshot(tiny_run, tmp_path):
    from rhodsph.movie import movie

    n_snap = io.read(tiny_run).sizes["t_snap"]
    info = movie(tiny_run, tmp_path / "a.gif", colour="speed", progress=False)
    assert info == {"output": str(tmp_path / "a.gif"), "frames": n_snap, "format": "gif"}
    assert _gif_frames(tmp_path / "a.gif") == n_snap == 6
    info = movie(tiny_run, tmp_path / "b.gif", max_frames=3, progress=False)
    assert info["frames"] == 3 and _gif_frames(tmp_path / "b.gif") == 3
    assert not list(tmp_path.glob(".*part*"))  # the temporary file is gone


@pytest.mark.skipif(shutil.which("ffmpeg") is not None, reason="ffmpeg present: .mp4 is an MP4")
def test_mp4_without_ffmpeg_is_the_gif_beside_it(tiny_run, tmp_path, capsys):
    from rhodsph.cli import main

    assert main(["movie", str(tiny_run), "-o", str(tmp_path / "run.mp4"), "--no-progress"]) == 0
    assert "no ffmpeg" in capsys.readouterr().err
    assert _gif_frames(tmp_path / "run.gif") == 6 and not (tmp_path / "run.mp4").exists()


def test_movie_refuses_bad_input(tiny_run, tmp_path, capsys):
    from rhodsph.cli import main

    for argv, word in [([str(tiny_run), "-o", str(tmp_path / "x.avi")], ".mp4 or .gif"),
                       ([str(tmp_path / "none.nc"), "-o", str(tmp_path / "x.gif")], "no such run"),
                       ([str(tiny_run), "-o", str(tmp_path / "x.gif"), "--fps", "0"], "fps"),
                       ([str(tiny_run), "-o", str(tmp_path / "x.gif"), "--max-frames", "0"], "max_frames")]:
        capsys.readouterr()
        assert main(["movie", *argv]) == 2, argv
        err = capsys.readouterr().err
        assert word in err and "Traceback" not in err, (argv, err)
    assert not list(tmp_path.glob("x.*"))
