"""A tree author tests recovery logic without physics: nodes replaced by scripted leaves, outcomes checked."""

from __future__ import annotations

from pathlib import Path
from xml.etree import ElementTree

import pytest

from handlebt.executive.cli import main

SHIPPED = sorted((Path(__file__).resolve().parent / "tree_tests").glob("*.yaml"))


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_the_shipped_subtrees_recover_as_their_tests_say(path, capsys):
    assert main(["test", str(path)]) == 0, capsys.readouterr().out


def test_a_wrong_expectation_fails_and_says_what_differed(write_tree, tmp_path, capsys):
    tree = Path(__file__).resolve().parent.parent / "trees" / "subtrees" / "attempt_grasp.yaml"
    test = write_tree(f"""
        tree: {tree}
        tests:
          - name: claims a missed grasp succeeds
            replace:
              verify: {{returns: [FAILURE], failure: missed}}
              "*": {{returns: [SUCCESS]}}
            expect: {{status: SUCCESS, not_ran: [release], blackboard: {{failure.reason: slipped}}}}
    """, "wrong.yaml")
    report = tmp_path / "report.xml"
    assert main(["test", str(test), "--junit", str(report)]) == 1
    out = capsys.readouterr().out
    assert "FAIL" in out and "the root ended FAILURE (missed at 'verify'), expected SUCCESS" in out
    assert "release ran, expected not to" in out and "blackboard failure.reason is 'missed', expected 'slipped'" in out
    suite = ElementTree.parse(report).getroot().find("testsuite")
    assert suite.get("tests") == "1" and suite.get("failures") == "1"


def test_a_malformed_test_file_is_a_located_error(write_tree, capsys):
    test = write_tree("""
        tree: nowhere.yaml
        tests: []
    """, "bad.yaml")
    assert main(["test", str(test)]) == 2
    assert "Traceback" not in capsys.readouterr().err
    test = write_tree("""
        tree: t.yaml
        tests:
          - replace: {verify: {returns: [MAYBE]}}
    """, "bad2.yaml")
    write_tree("inputs: [handle]\nroot: {verify: {check: grasp}}", "t.yaml")
    assert main(["test", str(test)]) == 2
    assert f"{test}:3:33: returns: expected a list of SUCCESS, FAILURE, RUNNING" in capsys.readouterr().err
