"""Pictures: worlds and paths (:mod:`.world`), the arm (:mod:`.arm`), trajectories, benchmarks.

Every function draws with matplotlib's Agg backend and writes PNG files; nothing opens a window.
"""
