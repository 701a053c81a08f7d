"""Tests of the grow job: part 6's tip in time from the command line (part 8)."""

import json

import pytest

from pollenpde.app import cli
from pollenpde.runs.storage import read_run

QUICK = "[vesicles]\nspacing = 0.4\n[dynamics]\nnodes = 40\nt_end = 600.0\ninterval = 50.0\n"


@pytest.fixture(scope="module")
def grown(tmp_path_factory):
    """(the output folder, its summary) of a quick grow run at the defaults."""
    folder = tmp_path_factory.mktemp("grow")
    config, out = folder / "grow.toml", folder / "out"
    config.write_text(QUICK)
    assert cli.main(["grow", "--config", str(config), "--out", str(out)]) == 0
    return out, json.loads((out / "summary.json").read_text(encoding="utf-8"))


def test_the_default_tip_grows_back_to_steady(grown):
    """A pulse of exocytosis on the default tip relaxes (its spectrum says so: the rightmost
    eigenvalue real and negative: measured −5.64e-3 1/s on 40 nodes of the rings on the
    graded grid, v̄ 1.208 µm/min), and the summary, its storage and its figures say so."""
    out, summary = grown
    assert summary["outcome"] == "steady" and not summary["oscillating"]
    assert summary["time_compilation"] < summary["time_stepping"] < summary["time_run"]
    assert summary["leading_eigenvalue_real"] == pytest.approx(-5.64e-3, rel=0.01)
    assert summary["leading_eigenvalue_imag"] == 0 and summary["period_s"] is None
    assert summary["mean_growth_rate_per_min"] == pytest.approx(1.208, rel=0.01)
    assert summary["definition"]["dynamics"]["nodes"] == 40
    assert summary["storage"] == "grow.h5" and (out / "grow.h5").is_file()
    for name in ("time_course", "spectrum", "shapes", "kymograph"):
        assert (out / f"grow_{name}.png").stat().st_size > 10_000


def test_the_microscope_record_reads_as_a_labs(grown, tmp_path):
    """kymograph.txt, read by the growth job with the command the summary prints, gives
    the numbers under `record`, and its mean rate is the run's own to 2 %."""
    out, summary = grown
    record = summary["record"]
    assert record["mean_growth_rate_per_min"] == pytest.approx(
        summary["mean_growth_rate_per_min"], rel=0.02
    )
    assert record["pixel_size"] == 0.216 and record["frame_interval"] == 4
    assert record["frames"] == 600 / 4 + 1
    words = record["command"].split()
    assert words[:3] == ["pollenpde", "growth", "kymograph.txt"]
    again = tmp_path / "growth"
    assert cli.main([words[1], str(out / words[2]), *words[3:], "--out", str(again)]) == 0
    analysed = json.loads((again / "summary.json").read_text(encoding="utf-8"))
    for key in ("mean_growth_rate_per_min", "median_growth_rate_per_min", "oscillating"):
        assert analysed[key] == record[key]


def test_a_grow_run_replays_from_its_storage(grown, tmp_path):
    """pollenpde replay grow.h5 gives the run's numbers back (the model rebuilt from the
    stored definition, the record from the stored frames) and a movie of its records."""
    out, summary = grown
    again = tmp_path / "replay"
    movie = again / "tip.gif"
    assert (
        cli.main(["replay", str(out / "grow.h5"), "--out", str(again), "--movie", str(movie)]) == 0
    )
    replayed = json.loads((again / "summary.json").read_text(encoding="utf-8"))
    for key in ("outcome", "mean_growth_rate_per_min", "leading_eigenvalue_real", "record"):
        assert replayed[key] == summary[key]
    from PIL import Image

    with Image.open(movie) as frames:
        assert frames.n_frames == 600 / 50 + 1


def test_the_transport_re_solved_on_the_dome_runs_and_replays(tmp_path):
    """[dynamics] deposition = "transport": the default tip whose R(s) is re-solved on its
    dome at every record is stable (the spectrum that counts R's response to the dome:
    measured −3.7e-4 1/s on 40 nodes, against −5.8e-3 carried), and its replay re-solves
    each record's R, so its numbers (the budget's too) come back."""
    config, out = tmp_path / "grow.toml", tmp_path / "out"
    config.write_text(QUICK + 'deposition = "transport"\n')
    assert cli.main(["grow", "--config", str(config), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["deposition"] == "transport"
    assert summary["outcome"] in ("steady", "departing")
    assert summary["leading_eigenvalue_real"] < 0
    again = tmp_path / "replay"
    assert cli.main(["replay", str(out / "grow.h5"), "--out", str(again)]) == 0
    replayed = json.loads((again / "summary.json").read_text(encoding="utf-8"))
    for key in ("outcome", "mean_growth_rate_per_min", "wall_budget_error", "record"):
        assert replayed[key] == summary[key]


def test_the_rings_finite_volumes_close_the_budget_and_replay(tmp_path, grown):
    """The default balances, the rings' finite volumes on the graded grid: the same tip
    as the differenced balances on the even grid to the grid's error (its leading
    eigenvalue on 40 nodes −5.64e-3 1/s against −5.80e-3, both converging to −5.73e-3),
    its wall's budget closed to round-off over the records, and its replay gives its
    numbers back."""
    config, out = tmp_path / "grow.toml", tmp_path / "out"
    config.write_text(QUICK + 'balances = "differenced"\npole_spacing = 1.0\n')
    assert cli.main(["grow", "--config", str(config), "--out", str(out)]) == 0
    differenced = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    out, summary = grown
    assert summary["outcome"] == differenced["outcome"] == "steady"
    assert summary["wall_budget_error"] < 1e-13 < differenced["wall_budget_error"]
    for key in ("leading_eigenvalue_real", "mean_growth_rate_per_min"):
        assert summary[key] == pytest.approx(differenced[key], rel=0.04)
    again = tmp_path / "replay"
    assert cli.main(["replay", str(out / "grow.h5"), "--out", str(again)]) == 0
    replayed = json.loads((again / "summary.json").read_text(encoding="utf-8"))
    for key in ("outcome", "mean_growth_rate_per_min", "wall_budget_error", "record"):
        assert replayed[key] == summary[key]


def test_a_labs_record_is_set_beside_the_run(tmp_path, public_data):
    """grow --compare RECORD: the growth job's analysis of the lab's record beside the
    model's (Damineli et al. 2017's 190815-A: 3.235 µm/min, a periodogram period of
    0.778 min, λ = v̄T = 2.66 µm on the wavelet's 0.82 min), and one figure of both."""
    config, out = tmp_path / "grow.toml", tmp_path / "out"
    config.write_text(QUICK)
    record = public_data("kymograph-190815-A")
    command = ["grow", "--config", str(config), "--out", str(out), "--compare", str(record),
               "--pixel-size", "0.216", "--frame-interval", "4"]  # fmt: skip
    assert cli.main(command) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    compared = summary["compared"]
    assert compared["record_mean_growth_rate_per_min"] == pytest.approx(3.235, rel=1e-3)
    assert compared["record_periodogram_period_min"] == pytest.approx(0.778, rel=1e-3)
    assert compared["record_advance_per_cycle_um"] == pytest.approx(
        compared["record_mean_growth_rate_per_min"] * compared["record_period_min"], rel=1e-12
    )
    assert (
        compared["model_mean_growth_rate_per_min"] == summary["record"]["mean_growth_rate_per_min"]
    )
    assert (out / "grow_compare.png").stat().st_size > 10_000
    assert "grow_compare.png" in summary["figures"] and "kymograph.txt" in summary["figures"]
    # the stored run holds no record (its definition rebuilds without it): it replays
    assert cli.main(["replay", str(out / "grow.h5"), "--out", str(tmp_path / "replay")]) == 0


def test_a_record_to_compare_without_its_scale_exits_2_before_the_run(tmp_path, capsys):
    record = tmp_path / "kymo.txt"
    record.write_text("\n".join("\t".join(["1"] * 20) for _ in range(20)) + "\n")
    out = tmp_path / "out"
    assert cli.main(["grow", "--out", str(out), "--compare", str(record)]) == 2
    err = capsys.readouterr().err
    assert "give the record's pixel size" in err and "Traceback" not in err
    assert not out.exists() or not any(out.iterdir())


RUNAWAY = """[vesicles]
spacing = 0.4
[tip]
extensibility_law = "fresh"
fusion_zone = "apex"
fusion_width = 2.0
[dynamics]
nodes = 40
t_end = 600.0
interval = 50.0
regulator = "calcium-exocytosis"
gain = 10000.0
relaxation_time = 0.5
perturbation = "calcium-step"
perturbation_size = 0.9
"""


def test_a_gain_that_runs_the_tip_away_ends_it_as_an_outcome(tmp_path):
    """χ = 10⁴ with a 90 % calcium step: the tip runs away (measured: an arrest at 450 s);
    the run ends as that outcome with its time, exit 0, its frames and summary written,
    and its replay says the same (the storage records how it ended)."""
    config, out = tmp_path / "grow.toml", tmp_path / "out"
    config.write_text(RUNAWAY)
    assert cli.main(["grow", "--config", str(config), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["outcome"] in ("burst", "arrest")
    assert 0 < summary["outcome_time_s"] < 600
    again = tmp_path / "replay"
    assert cli.main(["replay", str(out / "grow.h5"), "--out", str(again)]) == 0
    replayed = json.loads((again / "summary.json").read_text(encoding="utf-8"))
    assert (replayed["outcome"], replayed["outcome_time_s"]) == (
        summary["outcome"], summary["outcome_time_s"]
    )  # fmt: skip


@pytest.mark.parametrize(
    "section, message",
    [("[dynamics]\nt_end = 0.0\n", "t_end must be"),
     ("[dynamics]\nrelaxation_time = -4.0\n", "relaxation_time must be"),
     ("[dynamics]\nperturbation_size = 1.5\n", "perturbation_size must be"),
     ("[dynamics]\nt_end = 30.0\ninterval = 50.0\n", "would record no frame"),
     ("[dynamics]\nperturbation = 'calcium-step'\n", "needs a regulator"),
     ("[dynamics]\nregulator = 'calcium-hardening'\n", "set [tip] extensibility_law = 'fresh'"),
     ("[tip]\nshape_builder = 'orthogonal'\n", "the grow job needs 'mechanics'")],
)  # fmt: skip
def test_bad_dynamics_exit_2_before_anything_runs(tmp_path, capsys, section, message):
    config, out = tmp_path / "grow.toml", tmp_path / "out"
    config.write_text("[vesicles]\nspacing = 0.4\n" + section)
    assert cli.main(["grow", "--config", str(config), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not (out / "summary.json").exists()


def test_a_remeshed_run_stores_each_frames_nodes_and_replays(tmp_path, grown):
    """A run that remeshes (here at a coarsening of 0.1 %, far below what the runs of part
    8 need) goes on in parts into one grow.h5, finished, whose frames each hold their nodes;
    its replay gives its numbers back, remeshes and all, and it is the fixed-node run's
    to the grid's error."""
    config, out = tmp_path / "grow.toml", tmp_path / "out"
    config.write_text(QUICK + "remesh_tolerance = 0.001\n")
    assert cli.main(["grow", "--config", str(config), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    _, definition = grown
    assert summary["remeshes"] > 0 and definition["remeshes"] == 0
    assert summary["mean_growth_rate_per_min"] == pytest.approx(
        definition["mean_growth_rate_per_min"], rel=1e-3
    )
    _, stored = read_run(out / "grow.h5")
    assert stored.info["finished"] is True and len(stored) == 600 / 50 + 1
    assert len({frame["arc_length"].data.tobytes() for frame in stored}) == summary["remeshes"] + 1
    again = tmp_path / "replay"
    assert cli.main(["replay", str(out / "grow.h5"), "--out", str(again)]) == 0
    replayed = json.loads((again / "summary.json").read_text(encoding="utf-8"))
    for key in ("outcome", "mean_growth_rate_per_min", "remeshes", "record"):
        assert replayed[key] == summary[key]
