"""The engine: the YAML tree format, the node registry, the builder, and the runner on simulation time.

It knows nothing of handles, robots or the simulator. ``.yaml_source`` and ``.tree_loader``
read and validate trees (every problem located, ``.diagnostics``); ``.params`` declares what a
node (or a scene, a fault, a model file) takes; ``.registry`` holds the node types, the built-ins
(``.control_nodes``, ``.leaf_nodes``) and every plugin of the ``handlebt.nodes`` entry point;
``.builder`` makes a py_trees tree and ``.runner`` ticks it against a ``.world``, with
``.observer`` s watching. ``.schema``, ``.node_docs`` and ``.display`` describe trees.
It imports py_trees, PyYAML and numpy only.
"""
