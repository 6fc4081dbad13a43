"""A user collects rollouts into the experience store, fits W-MLE grasp models and samples from them."""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from handlebt.behaviours.model_files import load_grasp_model
from handlebt.executive.cli import main
from handlebt.executive.core.diagnostics import InputError
from handlebt.executive.core.runner import EpisodeResult
from handlebt.models import grasp_model
from handlebt.models.experience import ExperienceStore
from handlebt.models.task import EpisodeReport, GraspAttempt, Outcome

TREES = Path(__file__).resolve().parent.parent / "trees"
GRASP_ONCE = str(TREES / "grasp_and_pull.yaml")


def test_the_weighted_mle_is_the_weighted_mean_and_covariance_by_hand():
    points = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 2.0, 0.0]])
    mean, covariance = grasp_model.weighted_mle(points, np.array([2.0, 1.0, 1.0]))
    assert mean == pytest.approx([0.25, 0.5, 0.0])
    # Σ = Σ w (y-μ)(y-μ)ᵀ / Σ w, worked out on paper for these three points
    expected = np.array([[0.1875, -0.125, 0.0], [-0.125, 0.75, 0.0], [0.0, 0.0, 0.0]])
    assert covariance == pytest.approx(expected)


def test_frequency_duplication_is_the_same_estimator():
    rng = np.random.default_rng(4)
    points = rng.normal(size=(30, 3))
    weights = rng.integers(0, 6, size=30)
    weights[0] = 5
    mean, covariance = grasp_model.weighted_mle(points, weights.astype(float))
    duplicated = np.repeat(points, weights, axis=0)  # Algorithm 1: add w instances of each sample
    assert mean == pytest.approx(duplicated.mean(axis=0))
    assert covariance == pytest.approx(np.cov(duplicated.T, bias=True))


def attempt(position, outcome="grasp+pull") -> GraspAttempt:
    """A scored attempt on a horizontal bar at ``position`` in the handle frame."""
    return GraspAttempt(list(position), [0.6, 0.0, 0.9], "uniform", "horizontal_bar", outcome=Outcome(outcome))


def attempts_around(centre, n=20, spread=0.002, outcome="grasp+pull", seed=0):
    rng = np.random.default_rng(seed)
    return [attempt((np.asarray(centre) + rng.normal(0, spread, 3)).tolist(), outcome) for _ in range(n)]


def test_the_fit_weights_by_outcome_and_never_collapses():
    data = attempts_around([0.0, 0.0, 0.0], 10) + attempts_around([0.03, 0.0, 0.0], 10, outcome="fail")
    paper = grasp_model.fit("horizontal_bar", data)  # 5/3/1: successes pull the mean, failures still count
    assert paper.mean[0] == pytest.approx(0.03 / 6, abs=0.002)
    only = grasp_model.fit("horizontal_bar", data, grasp_model.WEIGHTINGS["success_only"])
    assert abs(only.mean[0]) < 0.002
    same_point = [attempt([0.01, 0.0, 0.0], "grasp")] * 12
    floored = grasp_model.fit("horizontal_bar", same_point, floor=0.003)
    assert np.linalg.eigvalsh(floored.covariance).min() == pytest.approx(0.003**2)
    with pytest.raises(ValueError, match="positive weight"):
        grasp_model.fit("horizontal_bar", attempts_around([0, 0, 0], 5, outcome="fail"),
                        grasp_model.WEIGHTINGS["success_only"])


def test_samples_stay_inside_the_box_even_when_the_mean_does_not():
    model = grasp_model.fit("horizontal_bar", attempts_around([0.05, 0.0, 0.0], 20, spread=0.02))
    bounds = np.array([0.02, 0.08, 0.02])
    rng = np.random.default_rng(0)
    samples = np.array([model.sample(rng, bounds) for _ in range(200)])
    assert np.all(np.abs(samples) <= bounds)


def test_a_model_file_round_trips_and_reads_as_yaml(tmp_path):
    model = grasp_model.fit("vertical_bar", attempts_around([-0.004, 0.01, 0.0], 15) +
                            attempts_around([0.02, 0.0, 0.0], 5, outcome="grasp"))
    path = tmp_path / "fridge.yaml"
    grasp_model.save(model, path)
    loaded = load_grasp_model(path)
    assert loaded.handle_class == "vertical_bar" and loaded.samples == 20
    assert loaded.outcomes == {"grasp+pull": 15, "grasp": 5, "fail": 0}
    assert loaded.mean == pytest.approx(model.mean, abs=1e-6)
    assert loaded.covariance == pytest.approx(model.covariance, abs=1e-9)
    assert loaded.weights == model.weights and len(loaded.model_id) == 12
    assert "frame: handle" in path.read_text()


def test_a_model_file_rewritten_while_a_process_runs_is_read_anew_and_each_reader_owns_its_copy(tmp_path):
    path = tmp_path / "drawer.yaml"
    grasp_model.save(grasp_model.fit("horizontal_bar", attempts_around([0.0, 0.01, 0.0], 20)), path)
    first, again = load_grasp_model(path), load_grasp_model(path)
    assert first is not again and np.array_equal(first.mean, again.mean)
    first.mean[1] = 9.0  # one reader's change reaches no other
    assert load_grasp_model(path).mean[1] == pytest.approx(0.01, abs=0.005)
    grasp_model.save(grasp_model.fit("horizontal_bar", attempts_around([0.0, -0.02, 0.0], 20)), path)  # --learn
    rewritten = load_grasp_model(path)
    assert rewritten.mean[1] == pytest.approx(-0.02, abs=0.005) and rewritten.model_id != again.model_id


@pytest.mark.parametrize(("edit", "message"), [
    (("mean: [", "mean: [0.0, "), "mean is a list of 4 items; expected a list of three numbers (m)"),
    (("format: handlebt.grasp_model/1", "format: other/2"), "format is 'other/2'"),
    (("frame: handle", "frame: world"), "frame is 'world'"),
    (("samples: 20", "samples: -3"), "samples is -3, below the minimum; expected an integer ≥ 0"),
])
def test_a_malformed_model_file_is_a_located_error(tmp_path, edit, message):
    path = tmp_path / "bad.yaml"
    grasp_model.save(grasp_model.fit("horizontal_bar", attempts_around([0, 0, 0], 20)), path)
    text = path.read_text()
    assert edit[0] in text
    path.write_text(text.replace(edit[0], edit[1], 1))
    with pytest.raises(InputError) as caught:
        load_grasp_model(path)
    assert message in str(caught.value)
    assert str(caught.value).startswith(f"{path}:")


def test_a_tree_naming_a_malformed_model_stops_before_running(write_tree, capsys):
    (write_tree("not: [a, model", "bad_model.yaml"))
    path = write_tree("""
        scene: {preset: drawer}
        inputs: [handle]
        root: {sample_grasp: {model: bad_model.yaml}}
    """)
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err
    assert "bad_model.yaml:1:" in err and "Traceback" not in err


def sample_sources(write_tree, model: str) -> list[dict]:
    path = write_tree(f"""
        scene: {{preset: drawer, randomize: false}}
        root:
          sequence:
            - detect_handle: {{}}
            - select_handle: {{}}
            - repeat: {{times: 30, child: {{sample_grasp: {{model: {model}, margin: 0.02}}}}}}
    """)
    from handlebt.executive.core.runner import run_episode
    from handlebt.executive.core.tree_loader import load_tree
    from handlebt.executive.simulation import simulated_world

    return run_episode(load_tree(path), 0, simulated_world).report.grasps


def test_sample_grasp_switches_from_uniform_to_the_model_once_a_file_exists(write_tree, tmp_path):
    before = sample_sources(write_tree, "drawer.yaml")
    assert {g.source for g in before} == {"uniform"}
    assert "no model file at drawer.yaml" in before[0].fallback
    model = grasp_model.fit("horizontal_bar", attempts_around([-0.005, 0.01, 0.0], 30, spread=0.001))
    grasp_model.save(model, tmp_path / "drawer.yaml")
    after = sample_sources(write_tree, "drawer.yaml")
    assert {g.source for g in after} == {"gaussian"}
    positions = np.array([g.position for g in after])
    assert np.abs(positions.mean(axis=0) - [-0.005, 0.01, 0.0]).max() < 0.002
    assert positions.std(axis=0).max() < 0.004  # narrow like the model, not spread over the box
    grasp_model.save(grasp_model.fit("vertical_bar", attempts_around([0, 0, 0], 30)), tmp_path / "fridge.yaml")
    other = sample_sources(write_tree, "fridge.yaml")
    assert {g.source for g in other} == {"uniform"}
    assert "is for vertical_bar handles" in other[0].fallback


def fake_result(seed: int) -> EpisodeResult:
    grasp = attempt([0.001 * seed, 0.0, 0.0], "grasp+pull" if seed % 2 else "fail")
    report = EpisodeReport(grasped=bool(seed % 2), opened=0.3, kind="drawer", scene={"preset": "drawer"},
                           grasps=[grasp])
    return EpisodeResult(seed, "SUCCESS" if seed % 2 else "FAILURE", 1, 100, 1.6, 0.2, report=report)


class FakeTree:
    name, path = "fake", Path("fake.yaml")


def write_rows(path: str, first_seed: int, count: int) -> None:
    with ExperienceStore(path) as store:
        for seed in range(first_seed, first_seed + count):
            store.add(fake_result(seed), FakeTree, f"writer-{first_seed}")


def test_two_processes_write_the_store_at_once_without_losing_a_row(tmp_path):
    path = str(tmp_path / "shared.sqlite")
    ExperienceStore(path).close()
    context = multiprocessing.get_context("spawn")
    writers = [context.Process(target=write_rows, args=(path, start, 40)) for start in (0, 1000)]
    for writer in writers:
        writer.start()
    for writer in writers:
        writer.join(60)
        assert writer.exitcode == 0
    with ExperienceStore(path) as store:
        rows = store.rows()
        assert len(rows) == 80
        assert sorted(r["seed"] for r in rows) == [*range(40), *range(1000, 1040)]
        assert len(store.attempts("horizontal_bar")) == 80
    assert sqlite3.connect(path).execute("pragma integrity_check").fetchone()[0] == "ok"


def test_attempts_come_back_by_seed_whatever_order_the_workers_finished_in(tmp_path):
    with ExperienceStore(tmp_path / "s.sqlite") as store:
        for seed in (5, 2, 9, 1):  # as two workers might hand them back
            store.add(fake_result(seed), FakeTree, "batch")
        assert [round(a.position[0] * 1000) for a in store.attempts("horizontal_bar")] == [1, 2, 5, 9]
        assert [r["seed"] for r in store.rows()] == [5, 2, 9, 1]  # the rows themselves: as stored


def test_a_file_that_is_not_a_store_is_a_clear_error(tmp_path, capsys):
    bogus = tmp_path / "notes.sqlite"
    bogus.write_text("these are my notes, not a database\n" * 100)
    assert main(["collect", GRASP_ONCE, "--episodes", "1", "--store", str(bogus)]) == 2
    assert "is not a handlebt experience store" in capsys.readouterr().err
    assert main(["collect", GRASP_ONCE, "--episodes", "1", "--store", str(tmp_path / "no/such/dir/x.sqlite")]) == 2
    assert "does not exist" in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.parametrize("how", [signal.SIGINT, signal.SIGTERM, signal.SIGKILL])
def test_an_interrupted_collect_keeps_every_finished_episode(tmp_path, how):
    store = tmp_path / "experience.sqlite"
    process = subprocess.Popen([sys.executable, "-m", "handlebt", "collect", GRASP_ONCE, "--episodes", "200",
                                "--store", str(store), "--workers", "2"], stderr=subprocess.PIPE, text=True,
                               cwd=Path(__file__).resolve().parent.parent, start_new_session=True)
    deadline = time.monotonic() + 90
    rows = 0
    while rows < 3 and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.3)
        if store.exists():
            try:
                rows = sqlite3.connect(store, timeout=5).execute("select count(*) from rollouts").fetchone()[0]
            except sqlite3.OperationalError:
                rows = 0
    assert rows >= 3, process.stderr.read() if process.poll() is not None else "no rows in 90 s"
    if how == signal.SIGKILL:
        os.killpg(process.pid, signal.SIGKILL)  # the collector and its workers, with no chance to clean up
    else:
        process.send_signal(how)
    _, err = process.communicate(timeout=60)
    assert process.returncode == {signal.SIGINT: 130, signal.SIGTERM: 143, signal.SIGKILL: -9}[how], err
    assert "Traceback" not in err
    db = sqlite3.connect(store)
    assert db.execute("pragma integrity_check").fetchone()[0] == "ok"
    finished = db.execute("select count(*), count(grasps), count(outcome) from rollouts").fetchone()
    assert finished[0] >= rows and finished[0] == finished[1] == finished[2]  # no half-written row
    assert finished[0] < 200
    for (grasps,) in db.execute("select grasps from rollouts"):
        assert len(json.loads(grasps)) == 1  # every row whole: one attempt each in this tree


@pytest.mark.slow
def test_one_worker_or_two_give_the_same_rows(tmp_path):
    from handlebt.executive.bench.workers import bench_workers

    figures = bench_workers(episodes=4, workers=2, seed=30)
    assert figures["same_rows"]


@pytest.mark.slow
def test_batches_run_together_are_stored_as_if_run_apart(tmp_path):
    from handlebt.executive.core.tree_loader import load_tree
    from handlebt.executive.learning.collect import Batch, collect, collect_batches

    shipped = Path(__file__).resolve().parent.parent / "models" / "params" / "horizontal_bar.yaml"
    uniform, learned = load_tree(GRASP_ONCE), load_tree(GRASP_ONCE, overrides={"model": str(shipped)})
    batches = [Batch(uniform, [70, 71, 72], "uniform"), Batch(learned, [71, 72], "learned")]  # seeds shared
    compared = ("batch", "seed", "source", "outcome", "gx", "gy", "gz", "ticks")

    def rows(path):
        with ExperienceStore(path) as store:
            return sorted(tuple(r[k] for k in compared) for r in store.rows())

    with ExperienceStore(tmp_path / "together.sqlite") as store:
        results = collect_batches(batches, store, workers=2, progress=False)
    assert {name: sorted(r.seed for r in found) for name, found in results.items()} == {
        "uniform": [70, 71, 72], "learned": [71, 72]}
    with ExperienceStore(tmp_path / "apart.sqlite") as store:
        for batch in batches:
            collect(batch.tree, batch.seeds, store, workers=1, batch=batch.name, progress=False)
    assert rows(tmp_path / "together.sqlite") == rows(tmp_path / "apart.sqlite")
    assert {r[2] for r in rows(tmp_path / "apart.sqlite") if r[0] == "learned"} == {"gaussian"}
    with pytest.raises(ValueError, match="batch ids must differ"):
        collect_batches([batches[0], batches[0]], store, progress=False)


@pytest.mark.slow
def test_ray_gives_the_same_rows_as_the_process_pool(tmp_path, capsys):
    pytest.importorskip("ray")
    pool, on_ray = tmp_path / "pool.sqlite", tmp_path / "ray.sqlite"
    assert main(["collect", GRASP_ONCE, "--episodes", "4", "--seed", "60", "--store", str(pool), "--workers", "2"]) == 0
    assert main(["collect", GRASP_ONCE, "--episodes", "4", "--seed", "60", "--store", str(on_ray), "--workers", "2",
                 "--ray"]) == 0
    compared = ("seed", "outcome", "gx", "gy", "gz", "opened", "attempts", "ticks")

    def rows(path):
        with ExperienceStore(path) as store:
            return sorted(tuple(r[k] for k in compared) for r in store.rows())

    assert rows(pool) == rows(on_ray) and len(rows(pool)) == 4


def _ray_workers_running_an_episode() -> list[int]:
    """Process ids of Ray workers busy with an episode (Ray titles them by the task they run)."""
    found = []
    for entry in Path("/proc").iterdir():
        try:
            if entry.name.isdigit() and (entry / "cmdline").read_bytes().startswith(b"ray::_numbered_episode"):
                found.append(int(entry.name))
        except OSError:
            continue
    return found


@pytest.mark.slow
def test_four_ray_workers_write_the_pools_rows_though_one_is_killed_mid_episode(tmp_path):
    pytest.importorskip("ray")
    if not Path("/proc/self/cmdline").exists():
        pytest.skip("finds Ray's workers through /proc")
    pool, on_ray = tmp_path / "pool.sqlite", tmp_path / "ray.sqlite"
    assert main(["collect", GRASP_ONCE, "--episodes", "8", "--seed", "70", "--store", str(pool), "--workers",
                 "4"]) == 0
    collecting = subprocess.Popen([sys.executable, "-m", "handlebt", "collect", GRASP_ONCE, "--episodes", "8",
                                   "--seed", "70", "--store", str(on_ray), "--workers", "4", "--ray"],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    killed = None
    deadline = time.monotonic() + 600
    while killed is None and collecting.poll() is None and time.monotonic() < deadline:
        busy = _ray_workers_running_an_episode()
        if on_ray.exists() and len(busy) >= 2:  # episodes under way, and some stored: kill one mid-episode
            with ExperienceStore(on_ray) as store:
                if store.count() >= 1:
                    killed = busy[0]
                    os.kill(killed, signal.SIGKILL)
        time.sleep(0.2)
    _, err = collecting.communicate(timeout=600)
    assert killed is not None, "no Ray worker was caught mid-episode"
    assert collecting.returncode == 0, err
    compared = ("seed", "outcome", "gx", "gy", "gz", "opened", "attempts", "ticks")

    def rows(path):
        with ExperienceStore(path) as store:
            return sorted(tuple(r[k] for k in compared) for r in store.rows())

    assert rows(on_ray) == rows(pool) and [r[0] for r in rows(on_ray)] == list(range(70, 78))  # none lost, none twice


@pytest.mark.slow
def test_collect_train_and_refine_from_the_command_line(tmp_path, capsys):
    store, model = str(tmp_path / "x.sqlite"), str(tmp_path / "drawer.yaml")
    # enough uniform episodes that a few open (about one in five does): a success-only fit needs three
    assert main(["collect", GRASP_ONCE, "--episodes", "24", "--store", store, "--seed", "7"]) == 0
    assert "wrote 24 rows" in capsys.readouterr().out
    assert main(["train", "--store", store, "--handle", "horizontal_bar", "--out", model, "--weights", "success_only",
                 "--rounds", "2", "--tree", GRASP_ONCE, "--batch", "4"]) == 0
    out = capsys.readouterr().out
    assert "round 1: 24 attempts" in out and "round 2: 4 attempts" in out
    fitted = load_grasp_model(model)
    assert fitted.rounds == 2 and fitted.samples == 4
    with ExperienceStore(store) as db:
        sources = [r["source"] for r in db.rows()]
    assert sources[:24] == ["uniform"] * 24 and sources[24:] == ["gaussian"] * 4
    assert main(["train", "--store", store, "--handle", "knob", "--out", model]) == 2
    assert "no attempts on a 'knob' handle; it holds: horizontal_bar (28)" in capsys.readouterr().err
    assert main(["train", "--store", store, "--handle", "horizontal_bar", "--out", model, "--weights", "5,3"]) == 2
    assert "expected three weights" in capsys.readouterr().err


@pytest.mark.slow
def test_bench_paper_gives_the_same_rows_with_two_workers_and_the_lifelong_robot_beside_them(tmp_path, capsys):
    def rows_and_curves(workers: str) -> tuple[list, list]:
        assert main(["bench", "paper", "--episodes", "2", "--workers", workers, "--json", "--handle", "drawer",
                     "--out", str(tmp_path / workers)]) == 0
        report = json.loads(capsys.readouterr().out)
        for row in report["rows"]:
            row.pop("model")  # a path under --out
        return report["rows"], report["curves"]

    alone, beside = rows_and_curves("1"), rows_and_curves("2")
    assert alone == beside
    assert alone[0][-1]["method"] == "lifelong" and any(c["method"] == "lifelong" for c in alone[1])


@pytest.mark.slow
def test_bench_paper_trains_on_training_scenes_and_scores_on_the_split_asked_for(tmp_path, capsys):
    from handlebt.executive.learning.splits import Split, split_of

    out = tmp_path / "bench"
    assert main(["bench", "paper", "--episodes", "2", "--workers", "1", "--json", "--out", str(out),
                 "--split", "validation", "--handle", "drawer", "--handle", "lever_door"]) == 0
    report = json.loads(capsys.readouterr().out)
    rows = report["rows"]
    assert [(r["handle"], r["method"]) for r in rows] == [
        (handle, method) for handle in ("drawer", "lever_door")
        for method in ("uniform", "wmle-5-3-1-paper", "wmle-5-3-1", "success-only", "success-only-half-spread",
                       "success-only-half-spread-oracle", "cem", "lifelong")]
    for row in rows:
        assert row["split"] == "validation" and row["episodes"] == 2 and 0 <= row["pulls"] <= row["grasps"] <= 2
        assert row["detector"] == ("oracle" if row["method"].endswith("oracle") else "cnn")
        assert row["training_rollouts"] <= 4  # the budget: twice the rows' episodes
    with ExperienceStore(report["store"]) as store:
        seen: dict[str, set[int]] = {"eval": set(), "train": set()}
        for row in store.rows():
            seen["eval" if "-eval-" in row["batch"] else "train"].add(row["seed"])
    assert {split_of(s) for s in seen["train"]} == {Split.TRAINING}
    assert {split_of(s) for s in seen["eval"]} == {Split.VALIDATION}
    for model in report["models"]:
        facts = load_grasp_model(model).provenance
        assert {"handlebt", "command", "store", "batches", "detector", "rollouts"} <= set(facts), model
        assert facts["command"].startswith("handlebt bench paper")
        assert set(facts["detector_files"]) == {"handle_detector.pt", "handle_refiner.pt"}  # which networks looked
    assert {c["method"] for c in report["curves"]} == {"uniform", "success-only", "cem", "lifelong"}
    for figure in report["figures"]:
        assert Path(figure).stat().st_size > 5000
    assert main(["bench", "paper", "--handle", "wardrobe", "--out", str(out)]) == 2
    assert "--handle: no bench for 'wardrobe'; expected one of drawer, fridge, knob_cabinet, lever_door" in \
        capsys.readouterr().err

def test_training_validation_and_test_scenes_never_meet():
    from handlebt.executive.learning.splits import BLOCK, RANGES, REPLICATES, Split, seeds, split_of

    spans = list(RANGES.values())
    for a, b in ((0, 1), (0, 2), (1, 2)):
        assert not set(spans[a]) & set(spans[b])
    blocks = [set(seeds(Split.TEST, BLOCK, replicate)) for replicate in (0, 1, REPLICATES - 1)]
    assert not blocks[0] & blocks[1] and not blocks[1] & blocks[2]
    assert all(split_of(s) == Split.TEST for s in blocks[2])
    with pytest.raises(ValueError):
        seeds(Split.TRAINING, 10, replicate=0, offset=BLOCK - 5)


def test_training_rounds_refuse_to_run_on_validation_or_test_scenes(tmp_path, capsys):
    from handlebt.executive.learning.training import round_seeds

    assert round_seeds(100, 25, 2) == list(range(100, 125)) and round_seeds(100, 25, 3)[0] == 125
    with pytest.raises(InputError, match="outside the training seeds"):
        round_seeds(99_990, 25, 2)


def test_the_shipped_models_are_what_refitting_their_rollouts_gives():
    from handlebt.executive.bench.paper import refit_shipped
    from handlebt.models.detector import loaded_files

    for name in ("horizontal_bar", "vertical_bar", "knob", "lever"):
        shipped = load_grasp_model(TREES.parent / "models" / "params" / f"{name}.yaml")
        refit = refit_shipped(TREES.parent / "models" / "params" / f"{name}.rollouts.json")
        mine, theirs = refit.to_dict(), shipped.to_dict()
        for key in ("handle_class", "mean", "covariance", "weights", "samples", "outcomes", "floor", "rounds"):
            assert mine[key] == theirs[key], key
        assert shipped.provenance["command"].startswith("handlebt bench paper") and "--ship" in shipped.provenance[
            "command"]
        assert shipped.provenance["detector_files"] == loaded_files()  # fitted on what the shipped networks saw


def test_a_robot_learning_on_its_own_refits_after_every_episode_from_its_verdicts(tmp_path, capsys):
    store = tmp_path / "learn.sqlite"
    # one grasp and one pull, no retry: some of the 14 episodes fail, so the run exits 1 (an episode failed)
    assert main(["run", GRASP_ONCE, "--episodes", "14", "--seed", "0", "--learn", str(store), "--no-record",
                 "--json", "--set", "detector=oracle"]) == 1
    report = json.loads(capsys.readouterr().out)
    assert 0 < report["success_rate"] < 1
    assert [e["seed"] for e in report["episodes"]] == list(range(14))
    learning = report["learning"]
    assert learning["model"] == str((tmp_path / "learn.model.yaml").resolve()) and learning["labels"] == "judged"
    assert 0.8 <= learning["label_accuracy"] <= 1.0  # 12 of 14 here: the grasp check errs on the cautious side
    judged_successes = [sum(g["judged"] == "grasp+pull" for e in report["episodes"][:i + 1] for g in e["grasps"])
                        for i in range(14)]
    assert [r["episode"] for r in learning["refits"]] == list(range(9, 14))  # from the tenth attempt on, each
    for refit in learning["refits"]:  # a refit only once enough evidence, on every attempt so far
        assert refit["attempts"] == refit["episode"] + 1 >= 10
        assert refit["successes"] == judged_successes[refit["episode"]] >= 3
    sources = [e["grasps"][0]["source"] for e in report["episodes"] if e["grasps"]]
    first_refit = learning["refits"][0]["episode"]
    assert set(sources[:first_refit + 1]) == {"uniform"} and set(sources[first_refit + 1:]) == {"gaussian"}
    model = load_grasp_model(learning["model"])
    assert model.provenance["labels"] == "judged" and model.provenance["store"] == str(store)
    assert model.provenance["detectors"] == ["oracle"] and "detector_files" not in model.provenance
    with ExperienceStore(store) as db:
        assert db.count() == 14
    # a second run goes on from what the store holds
    main(["run", GRASP_ONCE, "--episodes", "1", "--seed", "14", "--learn", str(store), "--no-record", "--json",
          "--set", "detector=oracle"])
    again = json.loads(capsys.readouterr().out)
    assert again["episodes"][0]["grasps"][0]["source"] == "gaussian"
    before, after = again["learning"]["refits"]  # fitted on the stored 14 before it began, then with its own
    assert (before["episode"], before["attempts"], after["attempts"]) == (-1, 14, 15)
    assert main(["run", GRASP_ONCE, "--learn", str(store), "--set", "model=x.yaml"]) == 2
    assert main(["run", str(TREES / "smoke.yaml"), "--learn", str(tmp_path / "other.sqlite")]) == 2
    assert "has no `model` parameter" in capsys.readouterr().err and not (tmp_path / "other.sqlite").exists()
