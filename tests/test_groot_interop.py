"""A BehaviorTree.CPP / Groot2 user moves trees between handlebt and their tools, and watches runs in them.

Checked against the real implementations: BehaviorTree.CPP v4's factory, ``FileLogger2`` and
``Groot2Publisher`` (the ``behaviortreepy`` bindings) and a Groot2 client (``btview``).
"""

from __future__ import annotations

import json
import socket
import struct
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import behaviortreepy as btcpp
import msgpack
import pytest
import zmq

import handlebt as handlebt_api
from handlebt.executive.btcpp.btlog import MAGIC, BtLogWriter, read_btlog
from handlebt.executive.btcpp.export import export_tree
from handlebt.executive.btcpp.importer import import_tree
from handlebt.executive.btcpp.instance import TreeInstance
from handlebt.executive.btcpp.vocabulary import BtStatus
from handlebt.executive.cli import main
from handlebt.executive.core.display import render_text
from handlebt.executive.core.runner import run_episode
from handlebt.executive.core.tree_loader import load_tree
from handlebt.executive.shipped import SHIPPED_TREES
from handlebt.executive.simulation import validate_scene

SHIPPED = sorted(SHIPPED_TREES.glob("*.yaml"))


def handlebt(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "handlebt", *args], capture_output=True, text=True,
                          timeout=timeout)


def btcpp_factory(xml: str) -> btcpp.BehaviorTreeFactory:
    """BT.CPP's factory with every node the XML's model declares registered (as it would be in C++)."""
    factory = btcpp.BehaviorTreeFactory()
    for model in ET.fromstring(xml.split("?>", 1)[-1]).find("TreeNodesModel"):
        if model.tag in ("Action", "Condition"):
            factory.register_simple_action(model.get("ID"), lambda node: btcpp.NodeStatus.SUCCESS)
        elif model.tag == "Decorator":
            factory.register_simple_decorator(model.get("ID"), lambda status, node: status)
        else:
            assert model.tag == "SubTree", f"the bindings cannot register a {model.tag} {model.get('ID')}"
    return factory


def without_handlebt_ports(xml: str) -> str:
    """The XML with the ports of handlebt's own nodes dropped (BT.CPP's built-ins keep theirs).

    behaviortreepy 0.1.4 registers Python nodes without ports, and BT.CPP's factory refuses a port its
    registration does not declare; the unstripped file is checked by ``register_behavior_tree_from_text``.
    """
    root = ET.fromstring(xml.split("?>", 1)[-1])
    ours = {m.get("ID") for m in root.find("TreeNodesModel") if m.tag != "SubTree"}
    for tree in root.iter("BehaviorTree"):
        for element in tree.iter():
            if element.tag in ours:
                element.attrib = {k: v for k, v in element.attrib.items() if k == "name"}
    return ET.tostring(root, encoding="unicode")


def structure(xml: str) -> list[tuple[str, ...]]:
    """Every BehaviorTree (ID, fullpath) and node (tag, name, uid) of a tree's XML, in document order."""
    out = []
    for tree in ET.fromstring(xml).iter("BehaviorTree"):
        out.append(("BehaviorTree", tree.get("ID"), tree.get("_fullpath", "")))
        out.extend((e.tag, e.get("name"), e.get("_uid")) for e in tree.iter() if e is not tree)
    return out


def btcpp_instance_xml(tree_path: Path, tmp_path: Path) -> tuple[str, btcpp.Tree]:
    """The tree as BT.CPP itself instantiates it from handlebt's export: the XML its FileLogger2 writes."""
    exported = export_tree(tree_path, scene_validator=validate_scene)
    factory = btcpp_factory(exported)
    tree = factory.create_tree_from_text(without_handlebt_ports(exported))
    log_path = tmp_path / "btcpp.btlog"
    logger = btcpp.FileLogger(tree, str(log_path))
    del logger  # destroyed: the file is complete
    return read_btlog(log_path).xml, tree


@pytest.mark.parametrize("tree_path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_every_shipped_tree_exports_to_xml_that_behaviortree_cpp_loads_node_for_node(tree_path, tmp_path):
    exported = export_tree(tree_path, scene_validator=validate_scene)
    factory = btcpp_factory(exported)
    factory.register_behavior_tree_from_text(exported)  # BT.CPP's own check of IDs, children, subtrees
    main_id = ET.fromstring(exported.split("?>", 1)[-1]).get("main_tree_to_execute")
    assert main_id in factory.registered_behavior_trees()

    their_xml, _ = btcpp_instance_xml(tree_path, tmp_path)
    ours = TreeInstance(load_tree(tree_path, scene_validator=validate_scene))
    theirs = structure(their_xml)
    assert len(ours.nodes) == sum(1 for s in theirs if s[0] != "BehaviorTree")
    # the same nodes, numbered as BT.CPP numbers them, in the same subtree instances
    assert [s if s[0] == "BehaviorTree" else (s[0], s[2]) for s in structure(ours.xml)] == \
           [s if s[0] == "BehaviorTree" else (s[0], s[2]) for s in theirs]


def test_groot2_sees_the_same_tree_from_handlebt_as_from_behaviortree_cpp_itself(tmp_path):
    tree_path = SHIPPED_TREES / "open_drawer.yaml"
    _, their_tree = btcpp_instance_xml(tree_path, tmp_path)
    port = free_port_pair()
    their_publisher = btcpp.Groot2Publisher(their_tree, port)
    ours = _publisher(tree_path, port + 2)
    try:
        theirs_tree = groot_request(port, "T")
        ours_tree = groot_request(port + 2, "T")
        assert len(theirs_tree[0]) == len(ours_tree[0]) == 22  # header echoed, then the tree's 16-byte UUID
        theirs_names = [(s[0], s[2]) for s in structure(theirs_tree[1].decode()) if s[0] != "BehaviorTree"]
        ours_names = [(s[0], s[2]) for s in structure(ours_tree[1].decode()) if s[0] != "BehaviorTree"]
        assert theirs_names == ours_names
        theirs_status, ours_status = groot_request(port, "S")[1], groot_request(port + 2, "S")[1]
        assert len(theirs_status) == len(ours_status) == 3 * len(ours_names)
        uids = lambda buffer: sorted(int.from_bytes(buffer[i:i + 2], "little") for i in range(0, len(buffer), 3))  # noqa: E731
        assert uids(theirs_status) == uids(ours_status)
        board = msgpack.unpackb(groot_request(port + 2, "B", b"open-drawer")[1])
        assert list(board) == ["open-drawer"]
    finally:
        del their_publisher
        ours.close()


def _publisher(tree_path: Path, port: int):
    from handlebt.executive.btcpp.groot import GrootPublisher

    return GrootPublisher(load_tree(tree_path, scene_validator=validate_scene), port)


def groot_request(port: int, kind: str, payload: bytes | None = None) -> list[bytes]:
    context = zmq.Context.instance()
    request = context.socket(zmq.REQ)
    request.setsockopt(zmq.RCVTIMEO, 3000)
    request.setsockopt(zmq.LINGER, 0)
    request.connect(f"tcp://127.0.0.1:{port}")
    try:
        request.send_multipart([struct.pack("<BBI", 2, ord(kind), 42), *([payload] if payload is not None else [])])
        return request.recv_multipart()
    finally:
        request.close()


def free_port_pair() -> int:
    """A port whose next port is free too (the Groot2 publisher binds both)."""
    for _ in range(50):
        with socket.socket() as probe:
            probe.bind(("127.0.0.1", 0))
            port = probe.getsockname()[1]
        if port >= 65530:
            continue
        try:
            for candidate in (port, port + 1, port + 2, port + 3):
                with socket.socket() as check:
                    check.bind(("127.0.0.1", candidate))
            return port
        except OSError:
            continue
    raise RuntimeError("no free ports")


@pytest.mark.parametrize("tree_path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_a_tree_goes_to_xml_and_back_unchanged(tree_path, tmp_path):
    xml_path = tmp_path / f"{tree_path.stem}.xml"
    xml_path.write_text(export_tree(tree_path, scene_validator=validate_scene))
    imported = import_tree(xml_path, tmp_path / "back" / tree_path.name)
    for path, text in imported.files.items():
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    original = load_tree(tree_path, scene_validator=validate_scene)
    back = load_tree(imported.main, scene_validator=validate_scene)
    assert render_text(back) == render_text(original)
    assert (back.name, back.scene, back.blackboard, back.faults) == \
           (original.name, original.scene, original.blackboard, original.faults)
    assert _nodes(back.root) == _nodes(original.root)


def _nodes(spec) -> list:
    return [(spec.type, spec.name, {k: str(v) for k, v in spec.params.items()}), [_nodes(c) for c in spec.children]]


def test_an_imported_tree_runs_as_the_original_did(tmp_path):
    assert main(["export", "open_drawer", "-o", str(tmp_path / "open_drawer.xml")]) == 0
    assert main(["import", str(tmp_path / "open_drawer.xml"), "-o", str(tmp_path / "mine.yaml")]) == 0
    runs = [handlebt("run", tree, "--seed", "3", "--json", "--no-record", "--set", "model=null")
            for tree in ("open_drawer", str(tmp_path / "mine.yaml"))]
    results = [json.loads(done.stdout)["episodes"][0] for done in runs]
    for result in results:
        result.pop("wall_time")
    assert results[0] == results[1]
    assert results[0]["status"] == "SUCCESS"


GROOT2_SAVED = """<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4">
  <BehaviorTree ID="OpenDrawer">
    <Sequence>
      <Action ID="detect_handle" detector="cnn"/>
      <select_handle policy="highest"/>
      <RetryUntilSuccessful num_attempts="3">
        <SubTree ID="Grasp" _autoremap="true" force="35"/>
      </RetryUntilSuccessful>
      <Timeout msec="1500">
        <Action ID="pull" distance="0.3"/>
      </Timeout>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Grasp">
    <Fallback>
      <Sequence>
        <sample_grasp/>
        <approach/>
        <grasp force="{force}"/>
        <verify check="grasp"/>
      </Sequence>
      <ForceFailure>
        <release/>
      </ForceFailure>
    </Fallback>
  </BehaviorTree>
  <!-- Description of Node Models (used by Groot) -->
  <TreeNodesModel>
    <SubTree ID="Grasp">
      <input_port name="force" default="40" type="double"/>
    </SubTree>
    <Action ID="detect_handle"><input_port name="detector" type="std::string"/></Action>
  </TreeNodesModel>
</root>
"""


def test_a_tree_drawn_in_groot2_imports_validates_and_runs(tmp_path, capsys):
    (tmp_path / "groot.xml").write_text(GROOT2_SAVED)
    assert main(["import", str(tmp_path / "groot.xml")]) == 0
    tree = load_tree(tmp_path / "groot.yaml", scene_validator=validate_scene)
    assert tree.name == "OpenDrawer"
    grasp = (tmp_path / "subtrees" / "Grasp.yaml").read_text()
    assert "force: 40" in grasp and "'${force}'" in grasp
    timeout = tree.root.children[3]
    assert (timeout.type, timeout.params["duration"]) == ("timeout", 1.5)  # BT.CPP's milliseconds, in seconds
    assert tree.root.children[2].children[0].children[0].children[2].params["force"] == 35.0
    assert main(["import", str(tmp_path / "groot.xml")]) == 2  # the files exist: nothing is overwritten
    assert "--force" in capsys.readouterr().err


@pytest.mark.parametrize("xml, where, message", [
    ("<root BTCPP_format=\"4\">\n  <BehaviorTree ID=\"T\">\n    <Sequence>\n      <Frobnicate/>\n    </Sequence>\n"
     "  </BehaviorTree>\n</root>", ":4:7:", "unknown node ID 'Frobnicate'"),
    ("<root BTCPP_format=\"4\">\n  <BehaviorTree ID=\"T\">\n    <Action ID=\"detect_hadle\"/>\n"
     "  </BehaviorTree>\n</root>",
     ":3:5:", "did you mean 'detect_handle'?"),
    ("<root BTCPP_format=\"4\"><BehaviorTree ID=\"T\"><Parallel success_count=\"2\"><success/><success/>"
     "</Parallel></BehaviorTree></root>", ":1:45:", "expected failure_count"),
    ("<root BTCPP_format=\"4\"><BehaviorTree ID=\"T\"><retry_handle/></BehaviorTree>", ":1:", "not well-formed XML"),
    ("<root BTCPP_format=\"3\"><BehaviorTree ID=\"T\"><AlwaysSuccess/></BehaviorTree></root>", ":1:1:",
     "handlebt reads BehaviorTree.CPP v4 XML"),
    ("<root BTCPP_format=\"4\"><BehaviorTree ID=\"T\"><SubTree ID=\"Missing\"/></BehaviorTree></root>", ":1:45:",
     "names no <BehaviorTree>"),
    ("<root BTCPP_format=\"4\"><BehaviorTree ID=\"T\"><Script code=\"x:=1\"/></BehaviorTree></root>", ":1:45:",
     "no handlebt equivalent"),
    ("<root BTCPP_format=\"4\"><BehaviorTree ID=\"T\"><move_base forward=\"far\"/></BehaviorTree></root>", ":1:45:",
     "forward"),
    ("<root BTCPP_format=\"4\"><BehaviorTree ID=\"T\"><Inverter/></BehaviorTree></root>", ":1:45:",
     "needs exactly one child"),
    ("<root BTCPP_format=\"4\"><BehaviorTree ID=\"T\"><Switch2 variable=\"{x}\" case_1=\"a\" case_2=\"b\">"
     "<AlwaysSuccess/><AlwaysSuccess/></Switch2></BehaviorTree></root>", ":1:45:",
     "Switch2 needs 3 children (one per case, then the default), found 2"),
    ("<root BTCPP_format=\"4\"><BehaviorTree ID=\"T\"><Switch3 variable=\"{x}\" case_1=\"a\" case_2=\"b\">"
     "<AlwaysSuccess/><AlwaysSuccess/><AlwaysSuccess/><AlwaysSuccess/></Switch3></BehaviorTree></root>", ":1:45:",
     "Switch3 needs case_3"),
    ("<root BTCPP_format=\"4\" main_tree_to_execute=\"A\"><BehaviorTree ID=\"A\"><SubTree ID=\"B\"/></BehaviorTree>"
     "<BehaviorTree ID=\"B\"><SubTree ID=\"A\"/></BehaviorTree></root>", ":1:", "SubTree cycle: A → B → A"),
    ("<root BTCPP_format=\"4\"><handlebt><scene>{\"preset\": \"spaceship\"}</scene></handlebt>"
     "<BehaviorTree ID=\"T\"><AlwaysSuccess/></BehaviorTree></root>", ":1:34:", "unknown scene preset"),
])
def test_bad_xml_is_reported_at_its_line_and_column_without_a_traceback(xml, where, message, tmp_path):
    path = tmp_path / "bad.xml"
    path.write_text(xml)
    done = handlebt("import", str(path))
    assert done.returncode == 2
    assert "Traceback" not in done.stderr
    assert f"{path}{where}" in done.stderr and message in done.stderr, done.stderr
    assert not (tmp_path / "bad.yaml").exists()


def test_a_recorded_run_writes_a_replay_log_shaped_like_behaviortree_cpps_own(tmp_path, write_tree, fake_world):
    write_tree("""
        name: sub
        root:
          sequence: [{wait: {duration: 0.05}}, {success: }]
        """, "subtrees/sub.yaml")
    path = write_tree("""
        name: main
        root:
          retry:
            attempts: 2
            child:
              sequence:
                children:
                  - include: subtrees/sub.yaml
                  - inverter: {child: {failure: }}
        """)
    tree = load_tree(path)
    ours = tmp_path / "ours.btlog"
    writer = BtLogWriter(ours, tree)
    run_episode(tree, 0, fake_world, observers=(writer,))
    writer.close()
    mine = read_btlog(ours)
    _, their_tree = btcpp_instance_xml(path, tmp_path)
    their_path = tmp_path / "theirs.btlog"
    logger = btcpp.FileLogger(their_tree, str(their_path))
    their_tree.tick_while_running()
    time.sleep(0.5)  # BT.CPP's logger writes from its own thread, and closes the file when destroyed
    logger.flush()
    del logger
    theirs = read_btlog(their_path)
    assert ours.read_bytes()[:len(MAGIC) + 1] == their_path.read_bytes()[:len(MAGIC) + 1]
    assert [s for s in structure(mine.xml)] == [s for s in structure(theirs.xml)]
    assert {t.uid for t in mine.transitions} == {t.uid for t in theirs.transitions}
    # the run took 0.05 s of sim time: the log says so, in order, and ends with the root's success
    times = [t.time for t in mine.transitions]
    assert times == sorted(times) and 0.04 <= times[-1] <= 0.1
    assert (mine.transitions[-1].uid, mine.transitions[-1].status) == (1, BtStatus.SUCCESS)


def test_btview_watching_a_live_run_sees_each_node_and_its_status(tmp_path, write_tree):
    path = write_tree("""
        name: watched
        scene: {preset: drawer}
        root:
          sequence:
            name: look then wait
            children:
              - detect_handle: {detector: oracle}
              - wait: {name: waiting, duration: 30}
        """)
    port = free_port_pair()
    run = subprocess.Popen([sys.executable, "-m", "handlebt", "run", str(path), "--groot", str(port),
                            "--no-record", "--max-sim-time", "60"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True)
    try:
        snapshot = ""
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and "RUNNING" not in snapshot:
            done = subprocess.run(["btview", "snapshot", "--port", str(port), "--no-color"], capture_output=True,
                                  text=True, timeout=30)
            snapshot = done.stdout
            time.sleep(0.5)
        lines = snapshot.splitlines()
        assert any("look then wait" in line and "RUNNING" in line for line in lines), snapshot
        assert any("detect_handle" in line and "SUCCESS" in line for line in lines), snapshot
        assert any("waiting" in line and "RUNNING" in line for line in lines), snapshot
    finally:
        run.terminate()
        run.wait(timeout=30)


def test_every_built_in_that_has_a_btcpp_twin_goes_there_and_back(write_tree, tmp_path):
    path = write_tree("""
        name: built-ins
        blackboard: {count: 0}
        root:
          sequence:
            memory: false
            children:
              - set_blackboard: {key: answer, value: 42}
              - selector: {memory: false, children: [{failure: }, {success: }]}
              - parallel: {policy: success_on_one, children: [{success: }, {running: }]}
              - parallel: {children: [{success: }, {wait: {duration: 0.1}}]}
              - repeat: {times: 2, child: {success: }}
              - failure_is_success: {child: {failure: }}
              - timeout: {duration: 2.5, child: {wait: {duration: 0.1}}}
              - condition: {key: answer, op: ">=", value: 40}
        """)
    exported = export_tree(path)
    tags = [e.tag for e in ET.fromstring(exported.split("?>", 1)[-1]).find("BehaviorTree").iter()][1:]
    assert tags[:6] == ["ReactiveSequence", "SetBlackboard", "ReactiveFallback", "AlwaysFailure", "AlwaysSuccess",
                        "Parallel"]
    assert {"Repeat", "ForceSuccess", "timeout", "condition", "wait", "running"} <= set(tags)
    (tmp_path / "b.xml").write_text(exported)
    imported = import_tree(tmp_path / "b.xml", tmp_path / "back.yaml")
    imported.main.write_text(imported.files[imported.main])
    original, back = load_tree(path), load_tree(imported.main)
    assert _nodes(back.root) == _nodes(original.root)
    assert back.blackboard == {"count": 0}


def test_a_switch_written_for_behaviortree_cpp_imports_and_chooses_as_it_would(tmp_path, fake_world):
    xml = ("<root BTCPP_format=\"4\"><BehaviorTree ID=\"T\"><Sequence>"
           "<SetBlackboard output_key=\"target\" value=\"door\"/>"
           "<Switch3 variable=\"{target}\" case_1=\"fridge\" case_2=\"door\" case_3=\"drawer\">"
           "<AlwaysFailure name=\"fridge\"/><AlwaysSuccess name=\"door\"/><AlwaysFailure name=\"drawer\"/>"
           "<AlwaysFailure name=\"other\"/></Switch3></Sequence></BehaviorTree></root>")
    (tmp_path / "switch.xml").write_text(xml)
    imported = import_tree(tmp_path / "switch.xml", tmp_path / "switch.yaml")
    imported.main.write_text(imported.files[imported.main])
    tree = load_tree(imported.main)
    switch = tree.root.children[1]
    assert (switch.type, switch.params["cases"]) == ("switch", ["fridge", "door", "drawer"])
    factory = btcpp_factory(export_tree(imported.main))  # and BT.CPP's own factory loads it back
    factory.register_behavior_tree_from_text(export_tree(imported.main))
    report = handlebt_api.run(imported.main, world=fake_world)
    assert report.episodes[0].status == "SUCCESS"  # the door's child ran: the others fail


def test_what_btcpp_ports_cannot_say_is_refused_at_its_place(write_tree, capsys):
    path = write_tree("""
        parameters: {name: world}
        root: {set_blackboard: {key: greeting, value: "hello ${name}"}}
        """)
    assert main(["export", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}:2:47: 'hello ${{name}}' builds a string from a parameter" in err, err
