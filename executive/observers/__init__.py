"""Observers of running trees (subclasses of ``handlebt.executive.core.observer.Observer``), and progress lines.

``.recorder`` streams every episode to a rerun recording; ``.progress`` prints progress of long
work on stderr.
"""
