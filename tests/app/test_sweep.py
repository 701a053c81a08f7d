"""Tests of parameter sweeps on Dask and of the reproduction report."""

import csv
import json
import os
import signal
import socket
import subprocess
import sys

import pytest

from pollenpde import ConfigError, read_run
from pollenpde.app import cli, sweep
from pollenpde.runs.sweep_spec import FIGURE_POINTS, load_spec

SPEC = """
job = "vesicles"
figures = false  # (the points' figures are tested below; they are most of a point's time)

[base.vesicles]
spacing = 0.8
inflow_density = 20.0

[product.vesicles]
diffusivity = [0.3, 0.5, 0.7, 1.0]
"""


@pytest.mark.slow
def test_sweep_on_a_local_cluster(tmp_path, dask_scheduler):
    """A sweep on a local cluster of its own; its reruns (skipping finished points,
    recomputing changed ones) on the tests' shared cluster, which starts faster."""
    spec, out = tmp_path / "sweep.toml", tmp_path / "out"
    spec.write_text(SPEC)
    local = ["sweep", str(spec), "--workers", "2", "--out", str(out)]
    assert cli.main(local) == 1  # one point fails: D = 0.3 cannot supply the secretion
    with (out / "results.csv").open() as stream:
        rows = list(csv.DictReader(stream))
    assert [row["status"] for row in rows] == ["failed", "done", "done", "done"]
    assert "prescribed secretion takes more vesicles" in rows[0]["error"]
    assert [row["reason"] for row in rows] == ["other", "", "", ""]  # (a refused input)
    assert (out / "point-000" / "error.txt").is_file()
    diffusivities = [float(row["vesicles.diffusivity"]) for row in rows]
    assert diffusivities == [0.3, 0.5, 0.7, 1.0]
    for row in rows[1:]:
        summary = json.loads((out / f"point-{int(row['point']):03d}" / "summary.json").read_text())
        assert float(row["delivered"]) == pytest.approx(summary["delivered"])
    assert (out / "sweep_vesicles_diffusivity.png").stat().st_size > 10_000
    import pyarrow.parquet

    table = pyarrow.parquet.read_table(out / "results.parquet").to_pylist()
    assert [row["status"] for row in table] == [row["status"] for row in rows]
    assert table[1]["delivered"] == pytest.approx(float(rows[1]["delivered"]))
    finished = [(out / f"point-00{k}" / "summary.json").stat().st_mtime_ns for k in (1, 2, 3)]

    command = ["sweep", str(spec), "--scheduler", dask_scheduler, "--out", str(out)]
    assert cli.main(command) == 1  # the rerun skips the finished points, reruns the failed one
    with (out / "results.csv").open() as stream:
        again = list(csv.DictReader(stream))
    assert [row["status"] for row in again] == ["failed", "skipped", "skipped", "skipped"]
    assert [
        (out / f"point-00{k}" / "summary.json").stat().st_mtime_ns for k in (1, 2, 3)
    ] == finished
    assert again[2]["delivered"] == rows[2]["delivered"]
    assert [row["fingerprint"] for row in again] == [row["fingerprint"] for row in rows]
    assert len({row["fingerprint"] for row in rows}) == 4

    spec.write_text(SPEC.replace("spacing = 0.8", "spacing = 0.6"))  # another [base]
    assert cli.main(command) == 1
    with (out / "results.csv").open() as stream:
        changed = list(csv.DictReader(stream))
    assert [row["status"] for row in changed] == ["failed", "done", "done", "done"]
    assert {row["fingerprint"] for row in changed}.isdisjoint(row["fingerprint"] for row in rows)
    assert all(changed[k]["delivered"] != rows[k]["delivered"] for k in (1, 2, 3))
    assert not (out / "point-000" / "summary.json").exists()  # a failure has no stale numbers

    config = tmp_path / "base.toml"
    config.write_text("[vesicles]\nsmoothing = 0.6\n")
    cli.main([*command, "--config", str(config)])  # another --config recomputes
    with (out / "results.csv").open() as stream:
        again = list(csv.DictReader(stream))
    assert [row["status"] for row in again][1:] == ["done"] * 3
    assert {row["fingerprint"] for row in again}.isdisjoint(row["fingerprint"] for row in changed)
    for row in again[1:]:  # each point's storage names the run it holds, not an earlier one
        stored, _ = read_run(out / f"point-{int(row['point']):03d}" / "vesicles.h5")
        assert stored.fingerprint() == row["fingerprint"]
        assert stored.vesicles.smoothing == 0.6


@pytest.mark.slow
def test_sweep_on_an_existing_cluster(tmp_path, dask_scheduler):
    spec, out = tmp_path / "sweep.toml", tmp_path / "out"
    spec.write_text('job = "wall"\n[product.wall]\nradius = [4.0, 6.0]\nnu = ["sine", "linear"]\n')
    command = ["sweep", str(spec), "--scheduler", dask_scheduler, "--out", str(out)]
    assert cli.main(command) == 0
    with (out / "results.csv").open() as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == 4 and {row["status"] for row in rows} == {"done"}
    for row in rows:  # the dome scales with the radius squared
        assert float(row["radius"]) == float(row["wall.radius"])
    areas = {(float(r["wall.radius"]), r["wall.nu"]): float(r["dome_area"]) for r in rows}
    assert areas[(6.0, "sine")] / areas[(4.0, "sine")] == pytest.approx(2.25, rel=1e-9)


@pytest.mark.parametrize(
    "text, match",
    [
        ('job = "dance"\n[product.wall]\nradius = [1.0]\n', "job must be one of"),
        ('job = "wall"\n[product.wall]\ncolour = [1.0]\n', r"\[wall\] has no key 'colour'"),
        ('job = "wall"\n[product.leaf]\nsize = [1.0]\n', r"unknown section \[leaf\]"),
        ('job = "wall"\n[product.wall]\nradius = 3.0\n', "must be a non-empty list"),
        ('job = "wall"\n', "either"),
        ('job = "wall"\n[base.wall]\nradius = -1.0\n[product.wall]\nnu = ["sine"]\n', "radius"),
        ('job = "wall"\npoints = 5\n', r"points must be a list of tables \[\[points\]\], got 5"),
        ('job = "wall"\npoints = [1, 2]\n', "points must be a list of tables"),
        ('job = "wall"\nbase = 5\n[product.wall]\nradius = [5.0]\n', "base must be a table"),
        (
            'job = "wall"\n[base]\nwall = 5\n[product.wall]\nradius = [5.0]\n',
            r"\[base\] wall must be a table",
        ),
        ('job = "wall"\nproduct = 5\n', r"\[product\] must be a table, got 5"),
        ('job = "vesicles"\n[product.vesicles]\n', "has no keys: it would sweep nothing"),
        (
            'job = "wall"\n[product.vesicles]\ndiffusivity = [0.1, 0.2]\n',
            r"job 'wall' reads the sections \[wall\]; sweeping vesicles.diffusivity would not",
        ),
        ('job = "wall"\n[product.wall]\nradius = [5.0, 5]\n', "points 0 and 1 are the same run"),
        # issue 36: a growth sweep was accepted and failed at every point
        (
            'job = "growth"\n[product.growth]\npixel_size = [0.2, 0.3]\n',
            "analyses a lab's record, which a sweep's points cannot carry",
        ),
        (
            'job = "wall"\n[product.wall]\n'
            + "".join(
                f"{key} = {list(range(1, 31))}\n" for key in ("pressure", "thickness", "num_points")
            ),
            r"the product has 2.7e\+04 points, more than 10000",
        ),
    ],
)
def test_bad_sweep_specs(tmp_path, text, match):
    path = tmp_path / "spec.toml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=match):
        load_spec(path)


def test_points_are_checked_and_converted_when_loaded(tmp_path):
    path = tmp_path / "spec.toml"
    path.write_text('job = "vesicles"\n[product.vesicles]\ndiffusivity = [1, 0.5]\n')
    spec = load_spec(path)
    assert [point["vesicles.diffusivity"] for point in spec.points] == [1.0, 0.5]
    assert all(isinstance(point["vesicles.diffusivity"], float) for point in spec.points)
    path.write_text('job = "vesicles"\n[product.vesicles]\ndiffusivity = [0.5, "fast"]\n')
    with pytest.raises(
        ConfigError, match=r"point 1 \[vesicles\] diffusivity must be of type float"
    ):
        load_spec(path)
    path.write_text('job = "vesicles"\n[product.vesicles]\nspacing = [0.4, 1e-5]\n')
    with pytest.raises(ConfigError, match=r"point 1 .*GiB"):
        load_spec(path)
    path.write_text(
        'job = "vesicles"\n[product.vesicles]\ngeometry = ["cartesian", "axisymmetric"]\n'
    )
    assert [d["vesicles"]["geometry"] for d in load_spec(path).definitions] == [
        "cartesian",
        "axisymmetric",
    ]


def test_unreachable_scheduler_exits_2(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(sweep, "CONNECT_SECONDS", 1)  # (Dask retries the refused port until then)
    path = tmp_path / "spec.toml"
    path.write_text('job = "wall"\n[product.wall]\nradius = [4.0]\n')
    command = ["sweep", str(path), "--scheduler", "tcp://127.0.0.1:9", "--out", str(tmp_path / "o")]
    assert cli.main(command) == 2
    err = capsys.readouterr().err
    assert "--scheduler tcp://127.0.0.1:9 cannot be reached" in err and "Traceback" not in err


def test_base_configuration_file(tmp_path):
    config, spec = tmp_path / "base.toml", tmp_path / "spec.toml"
    config.write_text("[vesicles]\nspacing = 0.5\nforward_speed = 0.6\n")
    spec.write_text(
        'job = "vesicles"\n[base.vesicles]\nspacing = 0.8\n'
        "[product.vesicles]\ndiffusivity = [0.2]\n"
    )
    loaded = load_spec(spec, base=config)
    assert loaded.base == {"vesicles": {"spacing": 0.8, "forward_speed": 0.6}}  # the spec wins
    config.write_text("[vesicles]\nspeed = 1.0\n")
    with pytest.raises(ConfigError, match="has no key 'speed'"):
        load_spec(spec, base=config)


def test_explicit_points(tmp_path):
    path = tmp_path / "spec.toml"
    path.write_text(
        'job = "fringe"\n[[points]]\nfringe.length = 4.0\n'
        "[[points]]\nfringe.length = 6.0\nfringe.orientation = 'sigmoid'\n"
    )
    spec = load_spec(path)
    assert spec.points == [
        {"fringe.length": 4.0},
        {"fringe.length": 6.0, "fringe.orientation": "sigmoid"},
    ]
    assert spec.parameters == ["fringe.length", "fringe.orientation"]


@pytest.mark.slow
def test_ctrl_c_of_a_sweep_keeps_the_finished_points(tmp_path):
    """SIGINT to the process group: exit 130, no traceback, the finished points in the table."""
    spec, out = tmp_path / "sweep.toml", tmp_path / "out"
    # points of about 1 s each on one worker (mostly figures), so the sweep still runs at Ctrl-C
    spec.write_text(
        'job = "vesicles"\n[base.vesicles]\nspacing = 0.5\ninflow_density = 20.0\n'
        't_end = 3000.0\ntime_stepping = "explicit"\n[product.vesicles]\n'
        "diffusivity = [0.5, 0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95]\n"
    )
    command = [sys.executable, "-m", "pollenpde", "sweep", str(spec), "--workers", "1"]
    # the child starts with SIGINT at its default, so that Python installs its handler
    # whatever disposition the test process inherited or was left with
    process = subprocess.Popen(
        [*command, "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True, start_new_session=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )  # fmt: skip
    reported = 0
    for line in process.stdout:  # type: ignore[union-attr]
        reported += " done " in line  # the client has two finished points
        if reported == 2:
            break
    os.killpg(process.pid, signal.SIGINT)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 130, (process.returncode, err)
    assert "Traceback" not in err
    assert "the same command continues the sweep" in err
    with (out / "results.csv").open() as stream:
        rows = list(csv.DictReader(stream))
    finished = [row for row in rows if row["status"] == "done"]
    assert len(finished) >= 2 and len(rows) == 10
    assert {row["status"] for row in rows} <= {"done", "interrupted"}
    for row in finished:
        summary = json.loads((out / f"point-{int(row['point']):03d}" / "summary.json").read_text())
        assert summary["fingerprint"] == row["fingerprint"]


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


@pytest.mark.slow
def test_sweep_on_a_cluster_without_a_shared_disk(tmp_path):
    """A real `dask scheduler` and two `dask worker` processes, each in its own folder:
    every point's files reach the client's --out, and a rerun skips every point."""
    from distributed import Client

    address = f"tcp://127.0.0.1:{_free_port()}"
    dask = [sys.executable, "-m", "dask"]
    homes = [tmp_path / name for name in ("scheduler", "worker-1", "worker-2")]
    for home in homes:
        home.mkdir()
    processes = [subprocess.Popen([*dask, "scheduler", "--host", "127.0.0.1", "--port",
                                   address.rsplit(":", 1)[1], "--no-dashboard"],
                                  cwd=homes[0], stderr=subprocess.DEVNULL)]  # fmt: skip
    try:
        with Client(address, timeout="60s") as client:
            processes += [
                subprocess.Popen([*dask, "worker", address, "--nthreads", "1", "--no-dashboard",
                                  "--local-directory", str(home)], cwd=home,
                                 stderr=subprocess.DEVNULL)
                for home in homes[1:]
            ]  # fmt: skip
            client.wait_for_workers(2, timeout=120)
        spec, out = tmp_path / "sweep.toml", tmp_path / "out"
        spec.write_text('job = "wall"\n[product.wall]\nradius = [4.0, 5.0, 6.0, 7.0]\n')
        command = ["sweep", str(spec), "--scheduler", address, "--out", str(out)]
        assert cli.main(command) == 0
        with (out / "results.csv").open() as stream:
            rows = list(csv.DictReader(stream))
        assert [row["status"] for row in rows] == ["done"] * 4
        for row in rows:
            folder = out / f"point-{int(row['point']):03d}"
            summary = json.loads((folder / "summary.json").read_text())
            assert summary["fingerprint"] == row["fingerprint"]
            assert all((folder / name).stat().st_size > 10_000 for name in summary["figures"])
        for home in homes[1:]:  # the workers kept nothing of the points
            assert not list(home.rglob("summary.json"))
        assert cli.main(command) == 0  # a rerun reads the client's folders: every point skipped
        with (out / "results.csv").open() as stream:
            assert {row["status"] for row in csv.DictReader(stream)} == {"skipped"}
    finally:  # the workers first: a worker whose scheduler has gone retries for 8 s
        for process in reversed(processes):
            process.terminate()
            process.wait(timeout=60)


@pytest.mark.slow
def test_point_figures_follow_the_spec(tmp_path, dask_scheduler):
    """figures = false draws no point's figures; asking for them later reruns those points
    (their numbers alone do not make them finished), and a third run skips them."""
    spec, out = tmp_path / "sweep.toml", tmp_path / "out"
    text = ('job = "vesicles"\n{figures}[base.vesicles]\nspacing = 0.8\ntime_run = false\n'
            "[product.vesicles]\ndiffusivity = [0.5, 1.0]\n")  # fmt: skip
    spec.write_text(text.format(figures="figures = false\n"))
    command = ["sweep", str(spec), "--scheduler", dask_scheduler, "--out", str(out)]
    assert cli.main(command) == 0
    assert not list(out.glob("point-*/*.png"))
    assert (out / "sweep_vesicles_diffusivity.png").is_file()
    spec.write_text(text.format(figures="figures = true\n"))
    assert cli.main(command) == 0
    with (out / "results.csv").open() as stream:
        assert [row["status"] for row in csv.DictReader(stream)] == ["done", "done"]
    assert len(list(out.glob("point-000/*.png"))) == 2
    assert cli.main(command) == 0
    with (out / "results.csv").open() as stream:
        assert [row["status"] for row in csv.DictReader(stream)] == ["skipped", "skipped"]


def test_point_figures_default_by_the_sweep_size(tmp_path):
    path = tmp_path / "spec.toml"
    small = 'job = "wall"\n[product.wall]\nradius = [4.0, 5.0]\n'
    path.write_text(small)
    assert load_spec(path).figures
    values = ", ".join(f"{3 + 0.1 * k:.1f}" for k in range(FIGURE_POINTS + 1))
    path.write_text(f'job = "wall"\n[product.wall]\nradius = [{values}]\n')
    assert not load_spec(path).figures
    path.write_text("figures = 'yes'\n" + small)
    with pytest.raises(ConfigError, match="figures must be true or false"):
        load_spec(path)


TIP_WIDTHS = """
job = "tip"
figures = false
[base.vesicles]
spacing = 0.4
[base.tip]
fusion_zone = "annulus"
fusion_position = 5.0
[product.tip]
fusion_width = [4.0, 5.0]
"""


@pytest.mark.slow
def test_a_tip_sweep_over_the_zone_width_alone_draws_its_map(tmp_path, dask_scheduler):
    """Issue 28: a tip sweep that did not sweep vesicles.fringe_distance ended with
    "None is not in list" (exit 1) and no map, and exited 1 instead of 130 when
    interrupted."""
    spec, out = tmp_path / "tip.toml", tmp_path / "out"
    spec.write_text(TIP_WIDTHS)
    command = ["sweep", str(spec), "--scheduler", dask_scheduler, "--out", str(out)]
    assert cli.main(command) == 0
    assert (out / "sweep_tip_map.png").stat().st_size > 10_000
    with (out / "results.csv").open() as stream:
        rows = list(csv.DictReader(stream))
    assert [row["status"] for row in rows] == ["done", "done"]
    assert rows[0]["apex_curvature_times_radius"] != rows[1]["apex_curvature_times_radius"]


def test_an_interrupted_tip_sweep_exits_130(tmp_path, dask_scheduler, monkeypatch, capsys):
    spec, out = tmp_path / "tip.toml", tmp_path / "out"
    spec.write_text(TIP_WIDTHS)
    stored = sweep.store_point

    def store_then_stop(folder, files):  # Ctrl-C once the first point is stored
        stored(folder, files)
        raise KeyboardInterrupt

    monkeypatch.setattr(sweep, "store_point", store_then_stop)
    command = ["sweep", str(spec), "--scheduler", dask_scheduler, "--out", str(out)]
    assert cli.main(command) == 130
    err = capsys.readouterr().err
    assert "the same command continues the sweep" in err and "Traceback" not in err
    assert (out / "sweep_tip_map.png").is_file()


def test_a_smaller_sweep_removes_the_points_beyond_it(tmp_path, dask_scheduler, capsys):
    spec, out = tmp_path / "wall.toml", tmp_path / "out"
    command = ["sweep", str(spec), "--scheduler", dask_scheduler, "--out", str(out)]
    spec.write_text('job = "wall"\nfigures = false\n[product.wall]\nradius = [4.0, 5.0, 6.0]\n')
    assert cli.main(command) == 0
    spec.write_text('job = "wall"\nfigures = false\n[product.wall]\nradius = [4.0]\n')
    assert cli.main(command) == 0
    assert sorted(path.name for path in out.glob("point-*")) == ["point-000"]
    assert "removed point-001/, point-002/" in capsys.readouterr().out


@pytest.mark.parametrize(
    "swept, unread",
    [("[product.vesicles]\ngeometry = ['cartesian', 'axisymmetric']\n", "vesicles.geometry"),
     ("[product.vesicles]\nt_end = [1000.0, 2000.0]\n", "vesicles.t_end"),
     ("[product.tip]\nfusion_position = [1.0, 2.0]\n", "tip.fusion_position"),
     ("[base.tip]\nshape_builder = 'orthogonal'\n[product.tip]\nfluidity_width = [3.0, 4.0]\n",
      "tip.fluidity_width")],
)  # fmt: skip
def test_a_tip_sweep_over_a_key_the_tip_does_not_read_is_refused(tmp_path, swept, unread):
    """The tip runs the 3-D tube, steady, with the zone's own keys: a sweep over any other
    key (the dome zone's position, the mechanics' keys under the orthogonal step) would run
    identical points."""
    spec = tmp_path / "tip.toml"
    spec.write_text(f'job = "tip"\n{swept}')
    with pytest.raises(ConfigError, match=f"are the same run: job 'tip' does not read {unread}"):
        load_spec(spec)


def test_ctrl_c_at_any_moment_writes_the_table(tmp_path, monkeypatch, capsys):
    """SIGINT to the sweep's process alone, outside the wait for points (here, as the
    cluster starts): results.csv is written, every point interrupted (it wrote none)."""
    spec, out = tmp_path / "sweep.toml", tmp_path / "out"
    spec.write_text(SPEC)

    def interrupted(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(sweep, "_client", interrupted)
    assert cli.main(["sweep", str(spec), "--out", str(out)]) == 130
    with (out / "results.csv").open() as stream:
        assert [row["status"] for row in csv.DictReader(stream)] == ["interrupted"] * 4
    assert "the same command continues the sweep" in capsys.readouterr().err


def test_a_job_and_a_sweep_do_not_share_a_folder(tmp_path, capsys):
    """A tip run into a sweep's folder mixed their files."""
    out = tmp_path / "out"
    (out / "point-000").mkdir(parents=True)
    (out / "results.csv").write_text("point,status\n")
    assert cli.main(["wall", "--out", str(out)]) == 2
    assert "holds a sweep (results.csv, point-NNN/)" in capsys.readouterr().err
    job = tmp_path / "job"
    assert cli.main(["wall", "--out", str(job)]) == 0
    spec = tmp_path / "sweep.toml"
    spec.write_text(SPEC)
    assert cli.main(["sweep", str(spec), "--out", str(job)]) == 2
    assert "holds the results of a pollenpde job" in capsys.readouterr().err
