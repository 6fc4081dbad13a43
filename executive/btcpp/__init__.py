"""BehaviorTree.CPP v4 and Groot2 interoperation: the XML tree format, replay logs and live monitoring.

Use ``export`` to write a handlebt tree as BT.CPP XML (``handlebt export``),
``importer`` to read Groot2's XML back into YAML (``handlebt import``),
``btlog`` for ``FileLogger2`` replay logs and ``groot`` for
Groot2's live-monitoring protocol (``handlebt run --groot``). ``vocabulary`` is the
one place that says which handlebt node is which BT.CPP node, and how a value is written as a port.
"""
