"""A user detects handles with the shipped CNN (RGB-D in, 2D boxes out), retrains it, and measures it."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from handlebt.executive.cli import main
from handlebt.models import detector
from handlebt.models.detection_metrics import iou, mean_average_precision
from handlebt.sim.handle_gallery import render_frames


def test_mean_average_precision_scores_perfect_missed_and_wrong_detections():
    truth = [(np.array([[10, 10, 50, 20], [100, 100, 110, 160]], float), np.array([0, 1]))]
    perfect = [[{"class": 0, "score": 0.9, "box2d": [10, 10, 50, 20]},
                {"class": 1, "score": 0.8, "box2d": [100, 100, 110, 160]}]]
    assert mean_average_precision(truth, perfect, 4)[0] == pytest.approx(1.0)
    missed = [[perfect[0][0]]]
    overall, per_class = mean_average_precision(truth, missed, 4)
    assert per_class[0] == 1.0 and per_class[1] == 0.0 and overall == pytest.approx(0.5)
    shifted = [[{"class": 0, "score": 0.9, "box2d": [40, 10, 80, 20]}, perfect[0][1]]]
    assert mean_average_precision(truth, shifted, 4)[1][0] == 0.0  # IoU 0.14 < 0.5
    assert iou([0, 0, 10, 10], np.array([[5, 0, 15, 10]]))[0] == pytest.approx(1 / 3)


def test_pairwise_overlaps_among_a_frames_boxes_equal_iou_box_by_box():
    from handlebt.models.detection_metrics import pairwise_iou

    boxes = np.array([[0, 0, 10, 10], [5, 0, 15, 10], [40, 40, 44, 80], [41, 40, 45, 80]], np.float32)
    overlaps = pairwise_iou(boxes)
    assert np.array_equal(overlaps, np.stack([iou(box, boxes) for box in boxes]))
    assert overlaps[0, 1] == pytest.approx(1 / 3) and overlaps[0, 2] == 0.0 and np.allclose(np.diag(overlaps), 1)


def test_what_a_detector_missed_is_told_apart_from_how_much():
    from handlebt.models.detection_metrics import misses

    truth = [(np.array([[10, 10, 50, 14], [100, 100, 110, 160], [200, 20, 230, 50], [0, 200, 20, 220]], float),
              np.array([0, 0, 2, 3]))]
    found = [[{"class": 0, "score": 0.9, "box2d": [10, 10, 50, 14]},  # found
              {"class": 0, "score": 0.8, "box2d": [100, 125, 110, 160]},  # the right class, IoU 0.58: found
              {"class": 3, "score": 0.7, "box2d": [201, 20, 230, 50]},  # a lever called a knob
              {"class": 3, "score": 0.6, "box2d": [0, 200, 20, 207]}]]  # the knob's box, IoU 0.35: loose
    bars, vertical, levers, knobs = misses(truth, found, 4)
    assert bars == {"handles": 2, "found": 2, "loose_box": 0, "wrong_class": 0, "not_found": 0}
    assert vertical["handles"] == 0
    assert levers == {"handles": 1, "found": 0, "loose_box": 0, "wrong_class": 1, "not_found": 0}
    assert knobs == {"handles": 1, "found": 0, "loose_box": 1, "wrong_class": 0, "not_found": 0}
    (_, _, levers, _) = misses(truth, [found[0][:2]], 4)
    assert levers["not_found"] == 1


def test_false_detections_are_told_by_what_they_lie_on():
    from handlebt.models.detection_metrics import false_detections

    truth = [(np.array([[10, 10, 50, 14], [200, 20, 230, 50]], float), np.array([0, 2]))]
    found = [[{"class": 0, "score": 0.9, "box2d": [10, 10, 50, 14]},  # true
              {"class": 0, "score": 0.5, "box2d": [10, 10, 48, 14]},  # the same bar again
              {"class": 0, "score": 0.4, "box2d": [200, 30, 230, 42]},  # the lever's arm called a bar
              {"class": 0, "score": 0.3, "box2d": [10, 10, 22, 14]},  # a third of the bar
              {"class": 0, "score": 0.2, "box2d": [300, 200, 310, 210]},  # nothing there
              {"class": 2, "score": 0.8, "box2d": [200, 20, 230, 50]}]]  # true
    bars, _, levers, _ = false_detections(truth, found, 4)
    assert bars == {"detections": 5, "another_handle": 1, "duplicate": 1, "loose_box": 1, "background": 1}
    assert levers == {"detections": 1, "another_handle": 0, "duplicate": 0, "loose_box": 0, "background": 0}


@pytest.mark.slow
def test_a_short_training_run_learns_and_its_weights_round_trip(tmp_path):
    frames = list(render_frames(seed=7, count=16))
    net = detector.HandleNet()
    losses = detector.train(net, frames, steps=40, batch_size=8, crop=(96, 96), seed=0, report_every=10)
    assert len(losses) == 4 and losses[-1] < losses[0]
    path = tmp_path / "weights.pt"
    detector.save_weights(net, path)
    again = detector.load_weights(path)
    image = detector.to_tensor(detector.frame_input(frames[0].rgb, frames[0].depth)).unsqueeze(0)
    net.eval()
    with torch.no_grad():
        assert torch.allclose(net(image)[0], again(image)[0])
    (tmp_path / "bogus.pt").write_bytes(b"not weights")
    with pytest.raises(ValueError, match="not a handle detector weights file"):
        detector.load_weights(tmp_path / "bogus.pt")
    torch.save({"format": "handlebt.handle_detector/2", "width": 12, "classes": [], "state": {}}, tmp_path / "old.pt")
    with pytest.raises(ValueError, match=r"another version of the network .* retrain them"):
        detector.load_weights(tmp_path / "old.pt")


@pytest.mark.slow
def test_training_is_reproducible_for_a_seed():
    frames = list(render_frames(seed=8, count=6))
    torch.manual_seed(3)
    first = detector.HandleNet()
    torch.manual_seed(3)
    second = detector.HandleNet()
    detector.train(first, frames, steps=3, batch_size=4, crop=(64, 64), seed=3)
    detector.train(second, frames, steps=3, batch_size=4, crop=(64, 64), seed=3)
    for a, b in zip(first.state_dict().values(), second.state_dict().values(), strict=True):
        assert torch.equal(a, b)


def test_the_network_folded_for_inference_gives_what_it_gave_in_training():
    torch.manual_seed(0)
    net = detector.HandleNet()
    for module in net.modules():  # batch statistics that are not the identity, so that folding matters
        if isinstance(module, torch.nn.BatchNorm2d):
            module.running_mean.uniform_(-0.2, 0.2)
            module.running_var.uniform_(0.5, 2.0)
    frame = next(render_frames(seed=9, count=1))
    image = torch.from_numpy(detector.frame_input(frame.rgb, frame.depth)).unsqueeze(0)
    assert image.is_contiguous()  # planar, the layout ONNX Runtime's convolutions take
    with torch.no_grad():
        before = net.eval()(image)
        after = net.fold_batch_norm()(image)
    for was, now in zip(before, after, strict=True):
        assert torch.allclose(was, now, atol=1e-4)


def test_the_robot_runs_the_trained_networks_on_onnx_runtime_and_sees_what_torch_sees():
    from handlebt.executive.learning.detector_recipe import EVAL_SEED
    from handlebt.models.onnx_inference import CompiledHandleNet, CompiledRefiner
    from handlebt.models.refiner import crops, features, load_refiner


    net = detector.load_weights(detector.WEIGHTS)
    second = load_refiner(detector.REFINER_WEIGHTS, detector.file_digest(detector.WEIGHTS))
    compiled_net, compiled_refiner = detector.load_detector()
    assert isinstance(compiled_net, CompiledHandleNet) and isinstance(compiled_refiner, CompiledRefiner)
    frames = list(render_frames(seed=EVAL_SEED + 5, count=4))
    with torch.inference_mode():
        for frame in frames:
            image = torch.from_numpy(detector.frame_input(frame.rgb, frame.depth)).unsqueeze(0)
            for mine, torch_s in zip(compiled_net(image), net(image), strict=True):
                assert mine.shape == torch_s.shape and torch.allclose(mine, torch_s, atol=1e-4)
            found = detector.candidates(net, image, detector.CANDIDATE_THRESHOLD, detector.CANDIDATES)
            assert len(found.boxes) > 0
            inputs = (*crops(image[0], found.boxes), features(found))
            for mine, torch_s in zip(compiled_refiner(*inputs), second(*inputs), strict=True):
                assert torch.allclose(mine, torch_s, atol=1e-4)
            mine = detector.detect(compiled_net, frame.rgb, frame.depth, refiner=compiled_refiner)
            theirs = detector.detect(net, frame.rgb, frame.depth, refiner=second)
            assert [d["class"] for d in mine] == [d["class"] for d in theirs]  # the boxes to float rounding:
            assert np.allclose([d["box2d"] for d in mine], [d["box2d"] for d in theirs], atol=1e-3)
        odd = torch.rand(1, 4, 61, 87)  # any size: the decoder's upsampling matches torch's where it is not 2x
        channels_last = odd.contiguous(memory_format=torch.channels_last)
        for mine, torch_s in zip(compiled_net(channels_last), net(odd), strict=True):
            assert mine.shape == torch_s.shape and torch.allclose(mine, torch_s, atol=1e-4)


def test_only_the_layers_the_networks_use_are_translated():
    from handlebt.models.onnx_inference import CompiledHandleNet

    net = detector.HandleNet().fold_batch_norm()
    net.stem.append(torch.nn.Sigmoid())
    with pytest.raises(TypeError, match="no ONNX translation for Sigmoid"):
        CompiledHandleNet(net)
    with pytest.raises(ValueError, match="fold the network"):
        CompiledHandleNet(detector.HandleNet())


def test_the_shipped_weights_find_handles_in_scenes_never_trained_on():
    """The robot's own views of validation scenes, as its realistic camera delivers them (noise, holes): what
    ``detect_handle`` is asked about. (The gallery's harder, generic frames are ``detector eval``'s.)"""
    from handlebt.executive.learning.splits import Split, seeds
    from handlebt.sim.robot_views import render_robot_views

    net = detector.load_weights(detector.WEIGHTS)
    found = total = 0
    for frame in render_robot_views(seeds(Split.VALIDATION, 60, offset=77)):  # ~100 handles
        detections = detector.detect(net, frame.rgb, frame.depth)
        for box, kind in zip(frame.boxes, frame.classes, strict=True):
            total += 1
            mine = [d["box2d"] for d in detections if d["class"] == kind]
            found += bool(mine) and iou(box, np.array(mine)).max() >= 0.5
    assert total >= 20 and found / total >= 0.9


def _refused_look_with_the_cnn(write_tree, monkeypatch, capsys) -> str:
    """What a user running a tree that looks with the CNN is told when its files cannot be used (exit 2)."""
    import handlebt.behaviours.perception

    monkeypatch.setattr(handlebt.behaviours.perception, "_networks", {})
    path = write_tree("""
        scene: {preset: drawer}
        root: {detect_handle: {detector: cnn}}
    """)
    assert main(["run", str(path), "--no-record"]) == 2
    return capsys.readouterr().err


def test_the_shipped_weights_are_what_the_training_commands_write_by_default(monkeypatch, tmp_path):
    """The shipped dense network is `handlebt detector train` on ideal frames, then `--init` those weights for
    ``ADAPT_STEPS`` on realistic ones, and its refiner `detector train --stage refiner`. Run as a user types them
    (the training itself stood in for), the commands pass the settings the shipped files record."""
    from handlebt.executive.learning import detector_recipe as recipe
    from handlebt.executive.learning import detector_training

    asked: dict[str, dict] = {}

    def dense(frames, steps, seed, out, robot_views, *, width, sensors, init):
        asked["dense"] = {"frames": frames, "robot_views": robot_views, "steps": steps, "seed": seed,
                          "sensors": sensors, "init": None if init is None else init.name, "width": width}
        return {"width": width, "frames": frames, "robot_views": robot_views, "steps": steps, "loss": [0.0],
                "seconds": 0.0, "weights": str(out)}

    def second(weights, out, frames, robot_views, steps, seed, *, sensors):
        asked["refiner"] = {"frames": frames, "robot_views": robot_views, "steps": steps, "seed": seed,
                            "over": weights}
        return {"weights": str(weights), "candidates": 0, "frames": frames, "robot_views": robot_views,
                "steps": steps, "seconds": 0.0, "loss": [0.0], "refiner": str(out)}

    monkeypatch.setattr(detector_training, "train_detector", dense)
    monkeypatch.setattr(detector_training, "train_refiner", second)
    assert main(["detector", "train", "--init", str(detector.WEIGHTS), "--steps", str(recipe.ADAPT_STEPS),
                 "--weights", str(tmp_path / "adapted.pt")]) == 0
    assert main(["detector", "train", "--stage", "refiner", "--refiner", str(tmp_path / "refiner.pt")]) == 0
    shipped = torch.load(detector.WEIGHTS, weights_only=False)
    assert asked["dense"] == {**{key: shipped["meta"][key] for key in ("frames", "robot_views", "steps", "seed",
                                                                        "sensors", "init")},
                              "width": shipped["width"]}
    refiner = torch.load(detector.REFINER_WEIGHTS, weights_only=False)
    assert asked["refiner"] == {**{key: refiner["meta"][key] for key in ("frames", "robot_views", "steps", "seed")},
                                "over": detector.WEIGHTS}
    assert refiner["dense_sha256"] == detector.file_digest(detector.WEIGHTS)  # over the shipped dense network


def test_a_tree_asking_for_the_cnn_without_trained_weights_is_told_how_to_get_them(write_tree, monkeypatch,
                                                                                   tmp_path, capsys):
    monkeypatch.setattr(detector, "WEIGHTS", tmp_path / "handle_detector.pt")
    err = _refused_look_with_the_cnn(write_tree, monkeypatch, capsys)
    assert "cannot load the CNN detector" in err and "handlebt detector train" in err and "Traceback" not in err


def test_a_tree_whose_refiner_refines_other_dense_weights_is_told_to_retrain_it(write_tree, monkeypatch, tmp_path,
                                                                              capsys):
    weights = tmp_path / "handle_detector.pt"  # a dense network retrained in place of the shipped one
    detector.save_weights(detector.HandleNet(), weights)
    monkeypatch.setattr(detector, "WEIGHTS", weights)
    err = _refused_look_with_the_cnn(write_tree, monkeypatch, capsys)
    assert f"{detector.REFINER_WEIGHTS}: the CNN's second stage was trained over other dense weights" in err
    assert "--stage refiner" in err and "Traceback" not in err


def test_cnn_detections_are_named_and_clipped_to_the_image(monkeypatch, tmp_path):
    import handlebt.behaviours.perception

    weights = tmp_path / "handle_detector.pt"
    detector.save_weights(detector.HandleNet(), weights)
    monkeypatch.setattr(detector, "WEIGHTS", weights)
    monkeypatch.setattr(detector, "REFINER_WEIGHTS", tmp_path / "no_refiner.pt")  # the shipped one refines others
    monkeypatch.setattr(handlebt.behaviours.perception, "_networks", {})
    raw = [{"class": 1, "score": 0.7, "box2d": [-5.5, 100.2, 12.4, 180.9]},
           {"class": 3, "score": 0.4, "box2d": [330.0, 10.0, 340.0, 20.0]}]  # wholly outside: dropped
    monkeypatch.setattr(detector, "detect", lambda net, rgb, depth, threshold, refiner: raw)
    frame = next(render_frames(seed=9, count=1)).frame
    (found,) = handlebt.behaviours.perception.cnn_detector(frame)
    assert found["class"] == "vertical_bar" and found["score"] == 0.7 and found["mask"] is None
    assert found["box2d"] == [0, 100, 13, 181]


def test_evaluating_without_weights_is_a_clear_error(tmp_path, capsys):
    assert main(["detector", "eval", "--weights", str(tmp_path / "none.pt")]) == 2
    assert "--weights: no weights at" in capsys.readouterr().err


def test_one_seed_is_reported_with_what_each_class_missed(capsys):
    assert main(["detector", "eval", "--scenes", "2", "--seed", "400000"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("seed 400000: 2 held-out scenes (dense network and refiner): mAP@0.5 ")  # as shipped
    assert "handles not found (loose box/wrong class/not found): horizontal_bar " in out
    assert "false detections, on (another handle/duplicate/loose box/background): horizontal_bar " in out
    assert main(["detector", "eval", "--scenes", "2", "--seed", "400000", "--json"]) == 0
    figures = json.loads(capsys.readouterr().out)  # one seed: its figures alone, as before
    assert "seed" not in figures and set(figures["misses"]) == set(figures["false_detections"]) == set(detector.CLASSES)
    assert main(["detector", "eval", "--scenes", "2", "--seed", "400000", "--no-refiner"]) == 0
    assert capsys.readouterr().out.startswith("seed 400000: 2 held-out scenes (dense network): mAP@0.5 ")


def test_the_robot_looks_with_both_shipped_stages_and_another_dense_network_is_measured_alone(tmp_path, capsys):
    _, second = detector.load_detector()
    assert second is not None  # models/params/handle_refiner.pt, trained over the shipped dense weights
    other = tmp_path / "mine.pt"
    detector.save_weights(detector.HandleNet(), other)
    assert main(["detector", "eval", "--scenes", "1", "--weights", str(other)]) == 2  # the shipped refiner: not its
    err = capsys.readouterr().err
    assert "--weights: the refiner" in err and "add --no-refiner" in err and "Traceback" not in err
    assert main(["detector", "eval", "--scenes", "1", "--weights", str(other), "--no-refiner"]) == 0
    assert "(dense network)" in capsys.readouterr().out
    assert main(["detector", "eval", "--no-refiner", "--refiner", str(detector.REFINER_WEIGHTS)]) == 2
    assert "--no-refiner: measures the dense network alone" in capsys.readouterr().err
    assert main(["detector", "train", "--no-refiner"]) == 2
    assert "--no-refiner: chooses what eval measures" in capsys.readouterr().err


def test_a_detector_is_judged_on_several_seeds_by_its_mean_and_its_worst(capsys):
    assert main(["detector", "eval", "--scenes", "3", "--seed", "400000", "--seed", "500000", "--json"]) == 0
    figures = json.loads(capsys.readouterr().out)
    maps = [run["map50"] for run in figures["seeds"]]
    assert [run["seed"] for run in figures["seeds"]] == [400000, 500000]
    assert figures["map50_min"] == min(maps) and figures["map50_mean"] == pytest.approx(sum(maps) / 2, abs=1e-4)
    for name, lowest in figures["per_class_min"].items():
        seen = [run["per_class"][name] for run in figures["seeds"] if run["per_class"][name] is not None]
        assert lowest == (min(seen) if seen else None)
    for run in figures["seeds"]:  # each class's handles are found or missed for one of the reasons named
        for tally in run["misses"].values():
            assert tally["handles"] == tally["found"] + tally["loose_box"] + tally["wrong_class"] + tally["not_found"]
    assert main(["detector", "train", "--seed", "1", "--seed", "2"]) == 2  # frames come from one seed
    assert "--seed: train renders its frames from one seed, got 2" in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.parametrize("steps", ["1", "3", "10"])
def test_training_works_for_any_number_of_steps(tmp_path, capsys, steps):
    weights = tmp_path / "w.pt"
    assert main(["detector", "train", "--frames", "1", "--robot-views", "1", "--steps", steps,
                 "--weights", str(weights)]) == 0
    assert weights.stat().st_size > 10_000 and f"for {steps} steps" in capsys.readouterr().out


@pytest.mark.slow
def test_a_user_trains_a_narrower_network_to_look_faster_and_evaluates_it(tmp_path, capsys):
    weights = tmp_path / "narrow.pt"
    assert main(["detector", "train", "--width", "6", "--frames", "1", "--robot-views", "0", "--steps", "1",
                 "--weights", str(weights)]) == 0
    assert "a network of width 6" in capsys.readouterr().out
    assert detector.load_weights(weights).width == 6  # the file knows its width: eval needs no --width
    assert main(["detector", "eval", "--scenes", "1", "--weights", str(weights), "--no-refiner", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["scenes"] == 1


@pytest.mark.slow
def test_retraining_the_dense_network_where_the_robot_loads_it_says_its_refiner_must_follow(tmp_path, capsys,
                                                                                             monkeypatch):
    monkeypatch.setattr(detector, "WEIGHTS", tmp_path / "handle_detector.pt")
    refiner_copy = tmp_path / "handle_refiner.pt"
    refiner_copy.write_bytes(detector.REFINER_WEIGHTS.read_bytes())  # trained over the shipped dense weights
    monkeypatch.setattr(detector, "REFINER_WEIGHTS", refiner_copy)
    assert main(["detector", "train", "--frames", "1", "--robot-views", "0", "--steps", "1"]) == 0
    err = capsys.readouterr().err
    assert f"note: {refiner_copy}: a refiner trained over other dense weights" in err
    assert "--stage refiner" in err


def test_the_refiner_looks_at_a_candidate_square_for_its_class_and_stretched_for_its_edges():
    from handlebt.models import refiner

    inputs = torch.zeros(4, 240, 320)
    inputs[:, 100:180, 150:154] = 1.0  # a vertical bar 4 pixels wide, 80 tall
    square, stretched = refiner.crops(inputs, np.array([[150.0, 100.0, 154.0, 180.0]], np.float32))
    assert square.shape == stretched.shape == (1, 4, refiner.CROP, refiner.CROP)
    across = stretched[0, 0, refiner.CROP // 2]  # the middle row: the bar's 4 pixels of the crop's 12, magnified
    assert 10 <= int((across > 0.5).sum()) <= 11 and across[:8].max() == 0 and across[-8:].max() == 0
    down = square[0, 0, :, refiner.CROP // 2]  # the bar's 80 pixels fit in 24 of the square crop's 32
    assert 22 <= int((down > 0.5).sum()) <= 25


@pytest.mark.slow
def test_a_user_trains_a_refiner_over_the_dense_network_and_evaluates_both(tmp_path, capsys, monkeypatch):
    second = tmp_path / "refiner.pt"
    assert main(["detector", "train", "--stage", "refiner", "--frames", "6", "--robot-views", "2", "--steps", "4",
                 "--refiner", str(second)]) == 0
    assert "trained the refiner over" in capsys.readouterr().out and second.is_file()
    assert main(["detector", "eval", "--scenes", "3", "--seed", "400000", "--refiner", str(second), "--json"]) == 0
    figures = json.loads(capsys.readouterr().out)
    assert figures["refined"] is True and 0.0 <= figures["map50"] <= 1.0
    monkeypatch.setattr(detector, "REFINER_WEIGHTS", second)  # trained where perception looks: the robot uses it
    assert detector.load_detector()[1] is not None
    monkeypatch.setattr(detector, "REFINER_WEIGHTS", tmp_path / "none.pt")  # none there: the dense network alone
    assert detector.load_detector()[1] is None
    other = tmp_path / "other_dense.pt"  # a refiner refines the candidates of the network it was trained over
    other.write_bytes(detector.WEIGHTS.read_bytes() + b"\0")
    assert main(["detector", "eval", "--scenes", "1", "--weights", str(other), "--refiner", str(second)]) == 2
    assert "trained over other dense weights" in capsys.readouterr().err


def test_refiner_options_that_do_not_fit_are_told(tmp_path, capsys):
    assert main(["detector", "train", "--refiner", str(tmp_path / "r.pt"), "--steps", "1"]) == 2
    assert "--refiner: names the refiner's file, which only train --stage refiner writes" in capsys.readouterr().err
    assert main(["detector", "train", "--stage", "refiner", "--weights", str(tmp_path / "none.pt")]) == 2
    assert "--weights: no dense network at" in capsys.readouterr().err
    assert main(["detector", "train", "--robot-views", "2500"]) == 2
    assert "--robot-views: must be in [0, 2000] for the dense network" in capsys.readouterr().err
    for wrong in (["eval", "--width", "8"], ["train", "--stage", "refiner", "--width", "8"]):
        assert main(["detector", *wrong]) == 2
        assert "--width: sets the width of the dense network that train writes" in capsys.readouterr().err
    assert main(["detector", "eval", "--refiner", str(tmp_path / "none.pt")]) == 2
    assert "--refiner: no refiner at" in capsys.readouterr().err
    garbage = tmp_path / "garbage.pt"
    garbage.write_bytes(b"not torch")
    assert main(["detector", "eval", "--scenes", "1", "--refiner", str(garbage)]) == 2
    assert f"--refiner: {garbage}: not a handle refiner weights file" in capsys.readouterr().err
