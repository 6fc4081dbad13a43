"""``handlebt test``: tree tests without physics (``executive/tree_tests.py``), with a JUnit report for CI."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from handlebt.executive.cli.arguments import EXIT_FAILED, EXIT_INPUT, EXIT_OK, option_error
from handlebt.executive.core.diagnostics import InputError


def register(sub: Any) -> None:
    test = sub.add_parser("test", help="run tree tests: nodes replaced by scripted leaves, outcomes checked")
    test.add_argument("files", nargs="+", metavar="FILE", help="tree test files (YAML)")
    test.add_argument("--junit", metavar="REPORT.xml", help="also write the results as JUnit XML")
    test.set_defaults(handler=test_command)


def test_command(args: argparse.Namespace) -> int:
    from handlebt.executive.tree_tests import TreeTestResult, junit_xml, run_tree_tests

    results: list[TreeTestResult] = []
    invalid = 0
    for path in args.files:
        try:
            file_results = run_tree_tests(path)
        except InputError as exc:
            invalid += 1
            print(exc, file=sys.stderr)
            continue
        for result in file_results:
            results.append(result)
            print(f"{'PASS' if result.passed else 'FAIL'}  {path}: {result.name}")
            for problem in result.problems:
                print(f"      {problem}")
    if args.junit:
        report = Path(args.junit)
        try:
            report.write_text(junit_xml(results), encoding="utf-8")
        except OSError as exc:
            raise option_error("--junit", f"cannot write {report}: {exc.strerror}") from None
    failed = sum(not r.passed for r in results)
    print(f"{len(results) - failed} passed, {failed} failed")
    if invalid:
        return EXIT_INPUT
    return EXIT_FAILED if failed else EXIT_OK
