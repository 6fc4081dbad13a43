"""A demo plugin for handlebt: the ``handles_seen`` node (``nodes.py``) and a tree that uses it (``count.yaml``)."""
