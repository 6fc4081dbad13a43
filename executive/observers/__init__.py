"""Observers of running trees (subclasses of :class:`handlebt.executive.core.observer.Observer`), and progress lines.

:mod:`.recorder` streams every episode to a rerun recording; :mod:`.progress` prints progress of long
work on stderr.
"""
