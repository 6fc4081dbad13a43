"""Benchmarks: programs that measure and print the figures the docs' results report (``handlebt bench ...``).

One module per benchmark: the paper's experiment (:mod:`.paper`), success under faults
(:mod:`.faults`), the process pool (:mod:`.workers`), the recorder's cost (:mod:`.recording`), where a
tree episode's time goes (:mod:`.speed`), what ``detect_handle`` sees on the robot's own scenes
(:mod:`.perception`), and the simulator alone, without a tree (:mod:`.physics`,
driving :mod:`.scripted` episodes). Each runs the project's shipped trees
(:data:`handlebt.executive.shipped.SHIPPED_TREES`).
"""
