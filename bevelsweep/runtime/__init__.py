"""The runtime of a command: its signals (:mod:`.signals`), its workers (:mod:`.pool`) and their set-up
(:mod:`.worker`).  Nothing here knows of sweeps or files."""
