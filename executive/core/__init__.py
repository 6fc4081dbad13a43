"""The engine: the YAML tree format, the node registry, the builder, and the runner on simulation time.

It knows nothing of handles, robots or the simulator. :mod:`.yaml_source` and :mod:`.tree_loader`
read and validate trees (every problem located, :mod:`.diagnostics`); :mod:`.params` declares what a
node (or a scene, a fault, a model file) takes; :mod:`.registry` holds the node types, the built-ins
(:mod:`.control_nodes`, :mod:`.leaf_nodes`) and every plugin of the ``handlebt.nodes`` entry point;
:mod:`.builder` makes a py_trees tree and :mod:`.runner` ticks it against a :mod:`.world`, with
:mod:`.observer` s watching. :mod:`.schema`, :mod:`.node_docs` and :mod:`.display` describe trees.
It imports py_trees, PyYAML and numpy only.
"""
