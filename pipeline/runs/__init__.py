"""Log: what a run leaves on disk.

:mod:`.report` turns a ``CycleResult`` into ``report.json`` and the pictures; :mod:`.runlog` names
the run folders and writes the report and the trajectory plot; :mod:`.bench` runs many cycles in
worker processes (``pickdemo bench``) and summarises them; :mod:`.sheet` draws the objects'
contact sheet (``pickdemo objects sheet``), detecting as the cell does. Every file is written
atomically through :mod:`pipeline.atomic`.
"""
