"""A user runs trees made of the built-in nodes; time is simulation time, never the wall clock."""

from __future__ import annotations

import pytest

from handlebt.executive.core.runner import run_episode
from handlebt.executive.core.tree_loader import load_tree


def run(path, fake_world, **kwargs):
    return run_episode(load_tree(path), seed=kwargs.pop("seed", 0), world_factory=fake_world, **kwargs)


def test_a_sequence_of_waits_takes_their_sim_time(write_tree, fake_world):
    path = write_tree("""
        name: waits
        root:
          sequence:
            children:
              - wait: {duration: 0.5}
              - wait: {duration: 0.25}
    """)
    result = run(path, fake_world)
    assert result.status == "SUCCESS"
    assert result.sim_time == pytest.approx(0.75, abs=1 / 60 + 1e-9)


def test_timeout_counts_simulation_time_not_wall_time(write_tree, fake_world):
    path = write_tree("""
        root:
          timeout:
            duration: 2.0
            child: {wait: {duration: 30}}
    """)
    result = run(path, fake_world)
    assert result.status == "FAILURE"
    assert result.failure["reason"] == "timeout"
    assert result.sim_time == pytest.approx(2.0, abs=1 / 60 + 1e-9)
    assert result.wall_time < 2.0  # 120 ticks of a fake world are far quicker than 2 s


def test_timeout_lets_a_quick_child_finish(write_tree, fake_world):
    path = write_tree("""
        root: {timeout: {duration: 2.0, child: {wait: {duration: 1.0}}}}
    """)
    assert run(path, fake_world).status == "SUCCESS"


def test_retry_runs_the_child_up_to_attempts_times(write_tree, fake_world):
    path = write_tree("""
        blackboard: {tries: 0}
        root:
          retry:
            attempts: 3
            child:
              sequence:
                children:
                  - set_blackboard: {key: tries, value: counted}
                  - failure:
    """)
    result = run(path, fake_world)
    assert result.status == "FAILURE"
    assert result.failure["reason"] == "scripted"
    # three failures, each one tick, retried on the next tick
    assert result.ticks == 3


def test_selector_falls_back_and_condition_branches_on_the_blackboard(write_tree, fake_world):
    path = write_tree("""
        blackboard: {mode: fast, level: 3}
        root:
          sequence:
            children:
              - selector:
                  children:
                    - condition: {key: mode, op: "==", value: slow}
                    - condition: {key: level, op: ">=", value: 2}
              - condition: {key: mode, op: in, value: [fast, medium]}
              - condition: {key: nothing_here, op: missing}
              - inverter: {child: {condition: {key: level, op: "<", value: "{level}"}}}
    """)
    assert run(path, fake_world).status == "SUCCESS"


def test_condition_on_mismatched_types_fails_cleanly(write_tree, fake_world):
    path = write_tree("""
        blackboard: {level: three}
        root: {condition: {key: level, op: ">", value: 2}}
    """)
    result = run(path, fake_world)
    assert result.status == "FAILURE"
    assert "cannot compare" in result.failure["message"]


def test_a_recovery_branch_that_does_not_apply_leaves_the_failure_it_tested(write_tree, fake_world):
    # a selector tries a fallback only for one reason; when that test is false, the episode still says what failed
    path = write_tree("""
        root:
          selector:
            children:
              - failure: {name: the skill}
              - sequence:
                  name: only when out of reach
                  children:
                    - condition: {key: failure.reason, op: "==", value: unreachable}
                    - success: {}
    """)
    result = run(path, fake_world)
    assert result.status == "FAILURE"
    assert result.failure["reason"] == "scripted" and result.failure["node"] == "the skill"
    assert not any("condition_false" in event for event in result.events)  # a false test is no failure


def test_an_episode_that_fails_only_on_a_false_condition_says_which(write_tree, fake_world):
    path = write_tree("""
        blackboard: {mode: fast}
        root:
          sequence:
            children:
              - success: {}
              - condition: {name: slow only, key: mode, op: "==", value: slow}
    """)
    result = run(path, fake_world)
    assert result.status == "FAILURE"
    assert result.failure == {"reason": "condition_false", "node": "slow only",
                              "message": "mode='fast' is not == 'slow'"}


def test_parameters_can_come_from_the_blackboard(write_tree, fake_world):
    path = write_tree("""
        blackboard: {settle: 0.5}
        root: {wait: {duration: "{settle}"}}
    """)
    result = run(path, fake_world)
    assert result.status == "SUCCESS"
    assert result.sim_time == pytest.approx(0.5, abs=1 / 60 + 1e-9)


def test_a_blackboard_parameter_of_the_wrong_kind_fails_with_a_reason(write_tree, fake_world):
    path = write_tree("""
        blackboard: {settle: soon}
        root: {wait: {duration: "{settle}"}}
    """)
    result = run(path, fake_world)
    assert result.status == "FAILURE"
    assert result.failure["reason"] == "bad_parameter"


def test_parallel_and_status_decorators(write_tree, fake_world):
    path = write_tree("""
        root:
          sequence:
            children:
              - parallel:
                  policy: success_on_all
                  children:
                    - wait: {duration: 0.2}
                    - wait: {duration: 0.4}
              - failure_is_success: {child: {failure: }}
              - success_is_failure: {child: {success: }}
    """)
    result = run(path, fake_world)
    assert result.status == "FAILURE"
    assert result.sim_time == pytest.approx(0.4, abs=2 / 60)


def test_running_is_success_and_repeat(write_tree, fake_world):
    path = write_tree("""
        blackboard: {}
        root:
          sequence:
            children:
              - running_is_success: {child: {running: }}
              - repeat: {times: 3, child: {wait: {duration: 0.1}}}
              - inverter: {child: {success_is_running: {child: {failure: }}}}
    """)
    assert run(path, fake_world).status == "SUCCESS"


def test_a_tree_that_never_ends_stops_at_the_sim_time_limit(write_tree, fake_world):
    path = write_tree("root: {running: }")
    result = run(path, fake_world, max_sim_time=1.0)
    assert result.status == "FAILURE"
    assert result.failure["reason"] == "episode_timeout"


def test_each_episode_starts_with_a_fresh_blackboard(write_tree, fake_world):
    path = write_tree("""
        root:
          sequence:
            children:
              - condition: {key: leftover, op: missing}
              - set_blackboard: {key: leftover, value: 1}
    """)
    assert run(path, fake_world).status == "SUCCESS"
    assert run(path, fake_world).status == "SUCCESS"


def test_the_world_is_built_from_the_scene_and_closed(write_tree):
    worlds = []

    from tests.conftest import FakeWorld

    def factory(scene, seed):
        worlds.append(FakeWorld(scene, seed))
        return worlds[-1]

    path = write_tree("""
        scene: {preset: fridge, handle_friction: 0.5}
        root: {wait: {duration: 0.1}}
    """)
    run_episode(load_tree(path), seed=7, world_factory=factory, scene_override={"preset": "fridge", "distance": 0.6})
    assert worlds[0].scene == {"preset": "fridge", "handle_friction": 0.5, "distance": 0.6}
    run_episode(load_tree(path), seed=7, world_factory=factory, scene_override={"preset": "drawer"})
    assert worlds[1].scene == {"preset": "drawer"}  # another preset: the block was the fridge's
    assert worlds[0].seed == 7
    assert worlds[0].closed


def test_for_each_runs_its_child_once_per_item_with_the_item_on_the_blackboard(write_tree, fake_world):
    path = write_tree("""
        blackboard: {drawers: [{name: top}, {name: middle}, {name: bottom}], seen: []}
        root:
          for_each:
            items: "{drawers}"
            item: drawer
            child:
              sequence:
                - condition: {key: drawer.name, op: in, value: [top, middle, bottom]}
                - wait: {duration: 0.5}
    """)
    result = run(path, fake_world)
    assert result.status == "SUCCESS"
    assert result.sim_time == pytest.approx(1.5, abs=0.05)  # three items, half a second each


@pytest.mark.parametrize(("on_failure", "succeed_if", "status", "time"), [
    ("continue", "all", "FAILURE", 1.0),   # the middle item fails; the others still run
    ("continue", "any", "SUCCESS", 1.0),
    ("stop", "any", "FAILURE", 0.5),       # stops at the failing item
    ("continue", "always", "SUCCESS", 1.0),
])
def test_for_each_goes_on_or_stops_after_a_failure_and_succeeds_by_its_policy(write_tree, fake_world, on_failure,
                                                                              succeed_if, status, time):
    path = write_tree(f"""
        blackboard: {{items: [1, 2, 3]}}
        root:
          for_each:
            items: "{{items}}"
            on_failure: {on_failure}
            succeed_if: {succeed_if}
            child:
              sequence: [{{condition: {{key: item, op: "!=", value: 2}}}}, {{wait: {{duration: 0.5}}}}]
    """)
    result = run(path, fake_world)
    assert result.status == status
    assert result.sim_time == pytest.approx(time, abs=0.05)


def test_for_each_over_nothing_or_not_a_list(write_tree, fake_world):
    empty = write_tree("""
        blackboard: {items: []}
        root: {for_each: {items: "{items}", succeed_if: any, child: {wait: {duration: 1}}}}
    """, "empty.yaml")
    result = run(empty, fake_world)
    assert result.status == "FAILURE" and result.failure["reason"] == "missing_input"
    assert result.sim_time == 0
    scalar = write_tree("""
        blackboard: {items: 3}
        root: {for_each: {items: "{items}", child: {wait: {duration: 1}}}}
    """, "scalar.yaml")
    result = run(scalar, fake_world)
    assert result.status == "FAILURE" and result.failure["reason"] == "bad_parameter"


def test_a_process_freezes_what_outlives_its_first_episode_out_of_the_garbage_collectors_walks(write_tree):
    import subprocess
    import sys
    from pathlib import Path

    path = write_tree("""
        root: {wait: {duration: 0.1}}
    """)
    script = f"""
import gc
from handlebt.executive.core.runner import run_episode
from handlebt.executive.core.tree_loader import load_tree
from tests.conftest import FakeWorld
tree = load_tree({str(path)!r})
counts = [gc.get_freeze_count()]
for seed in range(3):
    run_episode(tree, seed, FakeWorld)
    counts.append(gc.get_freeze_count())
print(*counts)
"""
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True,
                          cwd=Path(__file__).resolve().parents[1])
    before, first, second, third = map(int, done.stdout.split())
    assert before == 0 and first > 1000  # the modules and all that outlived the first episode
    assert third <= second <= first  # frozen once (some frozen objects are freed): later ones stay collectable


def test_the_executives_leaves_and_decorators_tick_exactly_as_py_trees_own_do():
    """executive/core/ticking.py drops py_trees' per-tick bookkeeping, not its behaviour: the same calls
    in the same order, the same nodes yielded, and a leaf returning a non-status ends INVALID."""
    import py_trees
    from py_trees.common import Status

    from handlebt.executive.core.control_nodes import Retry
    from handlebt.executive.core.ticking import LeafTick

    script = [Status.RUNNING, Status.FAILURE, Status.RUNNING, "done", Status.RUNNING, Status.SUCCESS]

    def episode(leaf_base: tuple, retry: type) -> list:
        log, statuses = [], iter(script)

        class Scripted(*leaf_base):
            def initialise(self):
                log.append("initialise")

            def update(self):
                log.append("update")
                return next(statuses)

            def terminate(self, new_status):
                log.append(f"terminate {new_status}")

        root = py_trees.composites.Sequence("root", memory=True, children=[
            retry("retry", Scripted("leaf"), num_failures=3)])
        for _ in range(len(script)):
            log.append([node.name for node in root.tick()])
            log.append(str(root.status))
        return log

    theirs = episode((py_trees.behaviour.Behaviour,), py_trees.decorators.Retry)
    ours = episode((LeafTick, py_trees.behaviour.Behaviour), Retry)
    assert ours == theirs
    assert "terminate Status.INVALID" in ours and ours[-1] == str(Status.SUCCESS)
