"""Log: what a run leaves on disk.

:mod:`.report` turns a ``CycleResult`` into ``report.json`` and the pictures; :mod:`.runlog` names
the run folders and writes the report and the trajectory plot; :mod:`.bench` runs many cycles in
worker processes (``pickdemo bench``) and summarises them; :mod:`.atomic` writes every file
atomically (also used by :mod:`pipeline.objects` and the commands).
"""
