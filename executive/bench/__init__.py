"""Benchmarks: programs that measure and print the figures the docs' results report (``handlebt bench ...``).

One module per benchmark: the paper's experiment (``.paper``), success under faults
(``.faults``), the process pool (``.workers``), the recorder's cost (``.recording``), where a
tree episode's time goes (``.speed``), what ``detect_handle`` sees on the robot's own scenes
(``.perception``), and the simulator alone, without a tree (``.physics``,
driving ``.scripted`` episodes). Each runs the project's shipped trees
(``handlebt.executive.shipped.SHIPPED_TREES``).
"""
